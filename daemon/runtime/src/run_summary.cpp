#include "gpt/runtime/run_summary.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "gpt/panel/panel.hpp"
#include "gpt/runtime/recorder.hpp"

namespace gpt::runtime {

namespace {

bool resisting(core::State s) { return s == core::State::kResisting || s == core::State::kResistingTimer; }

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string yaml_of(const std::string& csv) {
  std::filesystem::path p(csv);
  p.replace_extension(".yaml");
  return p.string();
}

/// "0.052 s (sd 0.010 s, 12 steps)"
std::string delay_text(const SummaryStat& st) {
  if (st.n == 0) return "no step with a matching true toe-off";
  std::string s = fmt("%.3f s", st.mean());
  if (st.n > 1) s += " (sd " + fmt("%.3f s", st.sd()) + ", " + std::to_string(st.n) + " steps)";
  else s += " (1 step)";
  return s;
}

}  // namespace

double SummaryStat::mean() const noexcept { return n ? sum / static_cast<double>(n) : NAN; }

double SummaryStat::sd() const noexcept {
  if (n < 2) return NAN;
  const double m = static_cast<double>(n);
  return std::sqrt(std::max(0.0, (sum2 - sum * sum / m) / (m - 1.0)));
}

void RunSummary::attach(RecorderMeta& meta) {
  meta.on_sample = [this](const TelemetrySample& s) { add(s); };
  auto prev = std::move(meta.on_trial);
  meta.on_trial = [this, prev](bool saved, std::uint32_t trial, const std::string& file, double t_s) {
    if (prev) prev(saved, trial, file, t_s);
    trial_file(saved, trial, file);
  };
  auto prev_failed = std::move(meta.on_trial_failed);
  meta.on_trial_failed = [this, prev_failed](std::uint32_t trial, const std::string& file, const std::string& reason,
                                             double t_s) {
    if (prev_failed) prev_failed(trial, file, reason, t_s);
    std::lock_guard<std::mutex> lk(mu_);
    if (live_.recording_error.empty()) live_.recording_error = "trial " + std::to_string(trial) + ": " + reason;
  };
}

void RunSummary::add(const TelemetrySample& s) {
  std::lock_guard<std::mutex> lk(mu_);
  for (int i = 0; i < s.n_events && i < core::kMaxEventsPerStep; ++i) {
    const core::Event& e = s.events[i];
    if (e.kind == core::EventKind::kCommandRejected) {
      live_.notice = panel::rejection_notice(e.a, e.b);
      live_.notice_t_s = s.t_s;
      live_.notice_is_fault = false;
    } else if (e.kind == core::EventKind::kFaultRaised) {
      live_.notice = panel::fault_notice(e.bits);
      live_.notice_t_s = s.t_s;
      live_.notice_is_fault = true;
    }
  }
  if ((s.flags & kSampleTrialBegin) != 0 && !open_) begin(s);
  if (open_ && s.in_trial()) {
    row(s);
    if ((s.flags & kSampleTrialEnd) != 0) end(s);
  }
}

void RunSummary::begin(const TelemetrySample& s) {
  open_ = true;
  cur_ = TrialSummary{};
  cur_.number = s.trial;
  cur_.daemon_trial = s.trial;
  cur_.subject = s.op.subject;
  cur_.start_t_s = s.t_s;
  cur_.force_set_N = s.op.force_N;
  cur_.force_set_min_N = cur_.force_set_max_N = s.op.force_N;
  cur_.truth = true;
  cur_.residual_N = opt_.residual_N;
  have_prev_ = false;
  in_step_ = onset_found_ = window_open_ = awaiting_termination_ = false;
  step_force_N_ = SummaryStat{};
  termination_ref_s_ = step_onset_ref_s_ = -1.0;
  last_true_to_r_s_ = last_true_to_ur_s_ = -1e9;
  live_.daemon_trial = s.trial;
  live_.in_trial = true;
  live_.trial_start_t_s = s.t_s;
  live_.steps_resisted = 0;
}

void RunSummary::row(const TelemetrySample& s) {
  TrialSummary& t = cur_;
  ++t.rows;
  t.end_t_s = s.t_s;
  t.force_set_min_N = std::min(t.force_set_min_N, s.op.force_N);
  t.force_set_max_N = std::max(t.force_set_max_N, s.op.force_N);
  t.faults_seen |= s.faults;
  for (int i = 0; i < s.n_events && i < core::kMaxEventsPerStep; ++i)
    if (s.events[i].kind == core::EventKind::kCommandRejected) ++t.commands_rejected;
  const bool tv = s.truth.valid;
  if (!tv) t.truth = false;

  // True toe-offs (contact 1 -> 0 between consecutive rows), before the step
  // test so a toe-off on a step's first row counts (at or before).
  if (have_prev_ && tv && prev_.truth.valid) {
    if (prev_.truth.r_contact && !s.truth.r_contact) last_true_to_r_s_ = s.t_s;
    if (prev_.truth.ur_contact && !s.truth.ur_contact) last_true_to_ur_s_ = s.t_s;
  }
  const bool res = resisting(s.state);
  const bool was_res = have_prev_ && resisting(prev_.state);
  const double win = opt_.toe_off_window_s;
  if (res && !was_res) {  // a resisted step begins (Fig. 3.6: Ron·URoff -> Resisting)
    close_window();        // the previous step's force never fell below the residual
    awaiting_termination_ = false;
    in_step_ = true;
    onset_found_ = false;
    ++t.steps_resisted;
    live_.steps_resisted = t.steps_resisted;
    const double age = s.t_s - last_true_to_ur_s_;
    step_onset_ref_s_ = age >= 0.0 && age <= win ? last_true_to_ur_s_ : -1.0;
  }
  if (!res && was_res) {  // the step ended on the previous row
    in_step_ = false;
    if (onset_found_) {
      awaiting_termination_ = true;
      const double age = s.t_s - last_true_to_r_s_;
      termination_ref_s_ = age >= 0.0 && age <= win ? last_true_to_r_s_ : -1.0;
    }
  }
  const double force = s.truth.tension_N;
  if (in_step_ && !onset_found_ && tv && force > opt_.residual_N) {  // force onset (Fig. 3.9)
    onset_found_ = true;
    window_open_ = true;
    if (step_onset_ref_s_ >= 0.0) t.onset_delay_s.add(s.t_s - step_onset_ref_s_);
  }
  if (awaiting_termination_ && tv && force < opt_.residual_N) {  // force termination (Fig. 3.9)
    awaiting_termination_ = false;
    close_window();
    if (termination_ref_s_ >= 0.0) t.termination_delay_s.add(s.t_s - termination_ref_s_);
  }
  if (window_open_ && tv) {
    t.force_made_N.add(force);
    step_force_N_.add(force);
  }
  if (res) t.force_asked_N.add(s.force_des_N);
  prev_ = s;
  have_prev_ = true;
}

void RunSummary::close_window() {
  if (window_open_ && step_force_N_.n > 0) cur_.force_step_mean_N.add(step_force_N_.mean());
  window_open_ = false;
  step_force_N_ = SummaryStat{};
}

void RunSummary::end(const TelemetrySample& s) {
  close_window();
  cur_.complete = true;
  cur_.end_reason = trial_end_reason(s);
  done_.push_back(cur_);
  open_ = false;
  live_.in_trial = false;
}

void RunSummary::trial_file(bool saved, unsigned number, const std::string& csv_path) {
  std::lock_guard<std::mutex> lk(mu_);
  if (saved || !open_) return;
  cur_.number = number;
  cur_.csv = csv_path;
  cur_.yaml = yaml_of(csv_path);
}

std::vector<TrialSummary> RunSummary::trials() const {
  std::lock_guard<std::mutex> lk(mu_);
  std::vector<TrialSummary> v = done_;
  if (open_) {
    v.push_back(cur_);
    v.back().end_reason = "recorder-end";
  }
  return v;
}

RunSummary::Live RunSummary::live() const {
  std::lock_guard<std::mutex> lk(mu_);
  return live_;
}

std::string RunSummary::text() const { return format_run_summary(trials()); }

std::string format_run_summary(const std::vector<TrialSummary>& trials) {
  std::string o;
  if (trials.empty()) return "Run summary: no trial was started.\n";
  o += "Run summary: " + std::to_string(trials.size()) + (trials.size() == 1 ? " trial\n" : " trials\n");
  for (const TrialSummary& t : trials) {
    o += "Trial " + std::to_string(t.number) + ": " + fmt("%.1f s", t.end_t_s - t.start_t_s) + ", subject " +
         std::to_string(t.subject) + ", force set " + fmt("%.1f N", t.force_set_N);
    if (t.force_set_max_N != t.force_set_min_N)
      o += " (changed during the trial: " + fmt("%.1f", t.force_set_min_N) + " to " + fmt("%.1f N", t.force_set_max_N) +
           ")";
    o += ", ended by " + t.end_reason + "\n";
    o += "  steps resisted        " + std::to_string(t.steps_resisted) + "\n";
    o += "  mean force resisting  ";
    if (!t.truth) {
      o += "not measured (no force sensor in this backend's telemetry)\n";
    } else if (t.force_made_N.n == 0) {
      o += "none (the force never rose above " + fmt("%.1f N", t.residual_N) + ")\n";
    } else {
      o += fmt("%.1f N", t.force_made_N.mean()) + " made vs " + fmt("%.1f N", t.force_set_N) + " set";
      if (t.force_step_mean_N.n > 1) o += " (sd " + fmt("%.1f N", t.force_step_mean_N.sd()) + " step to step)";
      o += "\n";
    }
    if (t.force_asked_N.n > 0)
      o += "  mean force asked      " + fmt("%.1f N", t.force_asked_N.mean()) + " while resisting\n";
    if (t.truth) {
      o += "  onset delay           " + delay_text(t.onset_delay_s) + "\n";
      o += "  termination delay     " + delay_text(t.termination_delay_s) + "\n";
    } else {
      o += "  onset/termination     need the true foot contacts (simulation only)\n";
    }
    o += "  faults seen           " + (t.faults_seen ? panel::fault_words(t.faults_seen) : std::string("none")) + "\n";
    o += "  commands rejected     " + std::to_string(t.commands_rejected) + "\n";
    if (t.csv.empty()) {
      o += "  files                 none (recording off: gptd --record DIR)\n";
    } else {
      o += "  files                 " + t.csv + "\n";
      o += "                        " + t.yaml + "\n";
    }
  }
  return o;
}

}  // namespace gpt::runtime
