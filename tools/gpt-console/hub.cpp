// hub.cpp — gpt::console::Hub (see hub.hpp).
#include "hub.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <regex>

#include "gpt/core/types.hpp"
#include "gpt/dds/bridge.hpp"  // gpt::dds::command_allowed (the bridge's Fig. 3.6 table)
#include "gpt/runtime/telemetry.hpp"  // SampleFlag
#include "gpt/dds/json.hpp"
#include "gpt/dds/names.hpp"
#include "operator_link.hpp"

namespace gpt::console {

namespace {

namespace fs = std::filesystem;
using gpt::dds::EventKind;

double wall_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

/// A bounded char array from DDS as a string (stops at the first NUL or the end).
template <std::size_t N>
std::string str(const char (&a)[N]) {
  return std::string(a, strnlen(a, N));
}

constexpr std::uint8_t ev(EventKind k) { return static_cast<std::uint8_t>(k); }

bool walking(std::uint8_t state) {
  using core::State;
  return state == static_cast<std::uint8_t>(State::kNonResisting) ||
         state == static_cast<std::uint8_t>(State::kResisting) ||
         state == static_cast<std::uint8_t>(State::kResistingTimer);
}

/// Trial files the console serves are named as the recorder names them
/// (docs/recording.md: DIR/trial-NNNN.csv, 4 or more digits).
bool trial_csv_name(const std::string& path) {
  static const std::regex re("trial-[0-9]{4,}\\.csv");
  return std::regex_match(fs::path(path).filename().string(), re);
}

}  // namespace


std::vector<std::string> allowed_commands(std::uint8_t state) {
  using core::CommandKind;
  static const std::pair<CommandKind, const char*> kinds[] = {
      {CommandKind::kStart, "start"},
      {CommandKind::kStop, "stop"},
      {CommandKind::kReel, "reel"},
      {CommandKind::kManualReelStart, "manual_reel_start"},
      {CommandKind::kManualReelStop, "manual_reel_stop"},
      {CommandKind::kSetParam, "set"},
  };
  std::vector<std::string> v;
  if (state >= core::kStateCount) return v;
  for (const auto& [k, name] : kinds)
    if (gpt::dds::command_allowed(k, static_cast<core::State>(state))) v.emplace_back(name);
  return v;
}

Hub::Hub(std::uint32_t domain, std::string sender, Broadcast broadcast, bool own_commands,
         const dds_qos_t* participant_qos)
    : domain_(domain),
      client_(domain,
              own_commands ? gpt::dds::kClientAll
                           : (gpt::dds::kClientTelemetry | gpt::dds::kClientEvents | gpt::dds::kClientStatus),
              std::move(sender), participant_qos),
      broadcast_(std::move(broadcast)),
      own_commands_(own_commands) {
  own_senders_.push_back(client_.sender());
}

void Hub::add_sender(const std::string& sender) {
  std::lock_guard lk(mu_);
  own_senders_.push_back(sender);
}

void Hub::forget_sender(const std::string& sender) {
  std::lock_guard lk(mu_);
  std::erase(own_senders_, sender);
  for (auto it = acks_.begin(); it != acks_.end();) it = it->first.first == sender ? acks_.erase(it) : std::next(it);
}

Hub::~Hub() { stop(); }

void Hub::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { run(); });
}

void Hub::stop() {
  running_.store(false);
  if (thread_.joinable()) thread_.join();
}

double Hub::wall_of(const gpt_dds_Event& e, double received_wall_s) const {
  if (offset_known_ && str(e.daemon_id) == str(status_.daemon_id)) return offset_wall_s_ + e.t_s;
  return received_wall_s;
}

json Hub::event_json(const StoredEvent& s) const {
  const gpt_dds_Event& e = s.e;
  json j = gpt::dds::event_json(e);
  j["id"] = s.console_id;  // the console's own numbering, continuous across daemon restarts
  j["daemon_event_id"] = e.id;
  j["wall_time_s"] = wall_of(e, s.received_wall_s);
  j["own"] = std::find(own_senders_.begin(), own_senders_.end(), str(e.sender)) != own_senders_.end();
  if (e.kind == ev(EventKind::kHeelStrike) || e.kind == ev(EventKind::kToeOff))
    j["side"] = e.side == 0 ? "resisted" : "unresisted";
  return j;
}

json Hub::telemetry_json(const gpt_dds_Telemetry& t) const {
  json j = {
      {"t_s", t.t_s},
      {"state", gpt::dds::state_name(t.state)},
      {"state_id", t.state},
      // A brake calibration run (§2.3.1) is Resisting on the current schedule.
      {"calibrating", (t.flags & gpt::runtime::kSampleCalibrating) != 0},
      {"r_stance", t.r_stance},
      {"ur_stance", t.ur_stance},
      {"link_ok", t.link_ok},
      {"link_age_s", t.link_age_s},
      {"force_des_N", t.force_des_N},
      // The force made: the simulated cable tension (no load-cell member in
      // the telemetry yet); null on a rig.
      {"force_measured_N", t.truth_valid ? json(t.true_tension_N) : json(nullptr)},
      {"force_measured_source", t.truth_valid ? json("simulation truth") : json(nullptr)},
      {"theta_rad", t.theta_rad},
      {"omega_rad_s", t.omega_rad_s},
      {"brake_cmd_A", t.brake_cmd_A},
      {"motor_cmd_A", t.motor_cmd_A},
      {"faults", t.faults},
      {"fault_words", gpt::dds::fault_words_json(t.faults)},
      {"limits", t.limits},
      {"trial", t.trial},
      {"trial_running", walking(t.state)},
      {"trial_elapsed_s", trial_elapsed_s_},
      {"subject", t.subject},
      {"trial_force_N", t.trial_force_N},
      {"ramp_time_s", t.ramp_time_s},
      {"reel_speed_rad_s", t.reel_speed_rad_s},
      {"reel_tau0_Nm", t.reel_tau0_Nm},
      {"friction_comp_Nm", t.friction_comp_Nm},
      {"loop",
       {{"latency_p50_s", t.latency_p50_s},
        {"latency_p99_s", t.latency_p99_s},
        {"latency_max_s", t.latency_max_s},
        {"exec_p50_s", t.exec_p50_s},
        {"exec_p99_s", t.exec_p99_s},
        {"exec_max_s", t.exec_max_s},
        {"run_max_latency_s", t.run_max_latency_s},
        {"overruns", t.overruns},
        {"missed_cycles", t.missed_cycles},
        {"degraded", t.degraded},
        {"telemetry_drops", t.telemetry_drops}}},
      {"allowed", allowed_commands(t.state)},
  };
  if (t.truth_valid)
    j["truth"] = {{"r_contact", t.true_r_contact},
                  {"ur_contact", t.true_ur_contact},
                  {"tension_N", t.true_tension_N},
                  {"pelvis_x_m", t.true_pelvis_x_m},
                  {"pelvis_v_m_s", t.true_pelvis_v_m_s}};
  return j;
}

json Hub::status_json_locked() const {
  json j;
  j["console"] = {{"domain", domain_}, {"sender", client_.sender()}};
  if (!daemon_alive_) {
    j["daemon"] = nullptr;
    j["allowed"] = json::array();
    j["telemetry"] = nullptr;
    return j;
  }
  const gpt_dds_Status& s = status_;
  j["daemon"] = gpt::dds::status_json(s);
  // The state the page acts on: the newest telemetry of this daemon run if
  // it is fresh, else the status (published on change).
  const double age = latest_ ? wall_now_s() - latest_wall_s_ : 1e9;
  const std::uint8_t state = latest_ && age < 1.0 ? latest_->state : s.state;
  j["allowed"] = allowed_commands(state);
  j["telemetry"] = latest_ ? telemetry_json(*latest_) : json(nullptr);
  j["telemetry_age_s"] = latest_ ? json(age) : json(nullptr);
  return j;
}

json Hub::status_json() {
  std::lock_guard lk(mu_);
  return status_json_locked();
}

json Hub::events_json(std::size_t limit, std::uint64_t since, bool gait) {
  std::lock_guard lk(mu_);
  std::vector<const StoredEvent*> picked;
  for (auto it = events_.rbegin(); it != events_.rend() && picked.size() < limit; ++it) {
    if (it->console_id <= since) break;
    const bool is_gait = it->e.kind == ev(EventKind::kHeelStrike) || it->e.kind == ev(EventKind::kToeOff);
    if (is_gait && !gait) continue;
    picked.push_back(&*it);
  }
  json a = json::array();
  for (auto it = picked.rbegin(); it != picked.rend(); ++it) a.push_back(event_json(**it));
  return json{{"events", a}};
}

json Hub::trials_json_locked() const {
  json a = json::array();
  for (const auto& t : trials_) {
    const std::string base = "/api/trials/" + std::to_string(t.id);
    a.push_back({{"id", t.id},
                 {"daemon_id", t.daemon_id},
                 {"trial", t.trial},
                 {"file", t.file},
                 {"name", fs::path(t.file).stem().string()},
                 {"state", t.saved ? "saved" : "recording"},
                 {"started_t_s", t.started_t_s},
                 {"saved_t_s", t.saved ? json(t.saved_t_s) : json(nullptr)},
                 {"csv", t.saved ? json(base + "/csv") : json(nullptr)},
                 {"yaml", t.saved ? json(base + "/yaml") : json(nullptr)}});
  }
  return json{{"trials", a}};
}

json Hub::trials_json() {
  std::lock_guard lk(mu_);
  return trials_json_locked();
}

std::string Hub::hello_message() {
  std::lock_guard lk(mu_);
  json recent = json::array();
  std::vector<const StoredEvent*> picked;
  for (auto it = events_.rbegin(); it != events_.rend() && picked.size() < 100; ++it)
    if (it->e.kind != ev(EventKind::kHeelStrike) && it->e.kind != ev(EventKind::kToeOff)) picked.push_back(&*it);
  for (auto it = picked.rbegin(); it != picked.rend(); ++it) recent.push_back(event_json(**it));
  return dump(json{{"type", "hello"},
                   {"status", status_json_locked()},
                   {"events", recent},
                   {"trials", trials_json_locked()["trials"]}});
}

Hub::FileLookup Hub::trial_file(std::uint64_t id, bool yaml) {
  FileLookup r;
  std::lock_guard lk(mu_);
  const Trial* t = nullptr;
  for (const auto& x : trials_)
    if (x.id == id) t = &x;
  if (t == nullptr) {
    r.http_status = 404;
    r.reason = "no trial " + std::to_string(id) + " was announced to this console";
    return r;
  }
  if (!t->saved) {
    r.http_status = 409;
    r.reason = "trial " + std::to_string(id) + " is still recording";
    return r;
  }
  fs::path p = t->file;
  if (yaml) p.replace_extension(".yaml");  // the recorder's metadata beside the CSV (docs/recording.md)
  struct stat sb {};
  if (::lstat(p.c_str(), &sb) != 0) {
    r.http_status = 404;
    r.reason = "file " + p.string() + " cannot be found from the console: " + std::strerror(errno);
    return r;
  }
  if (!S_ISREG(sb.st_mode)) {
    r.http_status = 403;
    r.reason = "file " + p.string() + " is not a regular file";
    return r;
  }
  r.http_status = 200;
  r.file = {p.string(), p.filename().string()};
  return r;
}

CommandOutcome Hub::command(const gpt_dds_Command& c, double timeout_s, OperatorLink* via) {
  CommandOutcome out;
  {
    std::lock_guard lk(mu_);
    if (!daemon_alive_) {
      out.reason = "no daemon on DDS domain " + std::to_string(domain_);
      return out;
    }
    // The core's own command rules for this daemon's profile and limits
    // (gpt/core/command_check.hpp): what they refuse is not sent.
    const dds::Reason why = dds::precheck_command(c, &status_);
    if (why != dds::Reason::kNone) {
      out.result = CommandOutcome::kRejected;
      out.reason = dds::reason_name(static_cast<std::uint8_t>(why));
      return out;
    }
  }
  if (via == nullptr && !own_commands_) {
    out.reason = "this console sends commands only for a logged-in operator";
    return out;
  }
  // An operator's own participant may still be finishing its DDS Security
  // handshake with the daemon just after the login: it gets the
  // acknowledgement timeout to be matched.
  const bool matched = via != nullptr ? via->wait_command_reader(timeout_s) : client_.wait_command_reader(0.0);
  if (!matched) {
    out.reason = "the daemon's command reader on DDS domain " + std::to_string(domain_) + " is not matched" +
                 (via != nullptr ? " by identity " + via->identity() : std::string());
    return out;
  }
  std::uint32_t seq = 0;
  const std::string sender = via != nullptr ? via->sender() : client_.sender();
  if (via != nullptr) {
    seq = via->send(c);
  } else {
    std::lock_guard lk(send_mu_);
    seq = client_.send(c);
  }
  if (seq == 0) {
    out.reason = "could not write the command to DDS";
    return out;
  }
  const std::pair<std::string, std::uint32_t> key{sender, seq};
  std::unique_lock lk(mu_);
  const bool got = ack_cv_.wait_for(lk, std::chrono::duration<double>(timeout_s), [&] { return acks_.count(key) > 0; });
  if (!got) {
    char b[192];
    const bool stop = c.kind == static_cast<std::uint8_t>(gpt::core::CommandKind::kStop) ||
                      c.kind == static_cast<std::uint8_t>(gpt::core::CommandKind::kManualReelStop);
    // Nobody may assume that an unanswered Stop stopped anything.
    std::snprintf(b, sizeof b, "no acknowledgement from the daemon within %g s%s", timeout_s,
                  stop ? ": the STOP WAS NOT ACKNOWLEDGED, the device may still be running - stop it at the rig" : "");
    out.reason = b;
    return out;
  }
  out.event = acks_[key];
  acks_.erase(key);
  const bool accepted = out.event["kind_id"] == ev(EventKind::kCommandAccepted);
  out.result = accepted ? CommandOutcome::kAccepted : CommandOutcome::kRejected;
  if (!accepted) out.reason = out.event.value("reason", std::string("unknown reason"));
  return out;
}

void Hub::on_event(const gpt_dds_Event& e) {
  StoredEvent s{next_event_id_++, e, wall_now_s()};
  events_.push_back(s);
  while (events_.size() > kEventHistory) events_.pop_front();

  if ((e.kind == ev(EventKind::kCommandAccepted) || e.kind == ev(EventKind::kCommandRejected)) &&
      std::find(own_senders_.begin(), own_senders_.end(), str(e.sender)) != own_senders_.end()) {
    acks_[{str(e.sender), e.seq}] = event_json(s);
    while (acks_.size() > 256) acks_.erase(acks_.begin());
    ack_cv_.notify_all();
  }
  if (e.kind == ev(EventKind::kStateChanged) && e.a == static_cast<std::uint8_t>(core::State::kIdle) &&
      e.b == static_cast<std::uint8_t>(core::State::kNonResisting))
    start_t_by_trial_[{str(e.daemon_id), e.trial}] = e.t_s;

  if (e.kind == ev(EventKind::kTrialStarted) || e.kind == ev(EventKind::kTrialSaved)) {
    const std::string file = str(e.text);
    if (!trial_csv_name(file)) {
      std::fprintf(stderr, "gpt-console: ignoring a trial event naming '%s' (not a trial-NNNN.csv file)\n",
                   file.c_str());
      return;
    }
    Trial* t = nullptr;
    for (auto& x : trials_)
      if (x.daemon_id == str(e.daemon_id) && x.trial == e.trial) t = &x;
    if (t == nullptr) {
      trials_.push_back(Trial{trials_.size() + 1, str(e.daemon_id), e.trial, file, false, e.t_s, 0});
      t = &trials_.back();
    }
    t->file = file;
    if (e.kind == ev(EventKind::kTrialSaved)) {
      t->saved = true;
      t->saved_t_s = e.t_s;
    } else {
      t->started_t_s = e.t_s;
    }
    trials_changed_ = true;
  }
}

void Hub::run() {
  using Clock = std::chrono::steady_clock;
  auto last_push = Clock::now();
  std::string last_status;
  while (running_.load()) {
    std::vector<std::string> out;
    gpt_dds_Status st{};
    const bool alive = client_.wait_status(0.0, st);
    const auto tel = client_.take_telemetry(4096, 0.0);
    const auto evs = client_.take_events(0.0);
    {
      std::lock_guard lk(mu_);
      if (alive && str(st.daemon_id) != str(status_.daemon_id)) {
        latest_.reset();  // a new daemon run: its own time base
        offset_known_ = false;
        tel_trial_ = ~0u;
      }
      daemon_alive_ = alive;
      if (alive) status_ = st;
      const double now = wall_now_s();
      for (const auto& t : tel) {
        if (t.t_s < series_last_t_) series_last_t_ = -1e300;  // time base restarted
        if (t.trial != tel_trial_) {
          tel_trial_ = t.trial;
          const auto it = start_t_by_trial_.find({str(status_.daemon_id), t.trial});
          trial_t0_s_ = it != start_t_by_trial_.end() ? it->second : t.t_s;
        }
        if (walking(t.state)) trial_elapsed_s_ = std::max(0.0, t.t_s - trial_t0_s_);
        if (t.t_s - series_last_t_ >= 0.0099) {  // ≤ 100 Hz on the screen
          series_.push_back({t.t_s, t.force_des_N, t.truth_valid ? t.true_tension_N : NAN, t.r_stance ? 1.0 : 0.0,
                             t.ur_stance ? 1.0 : 0.0});
          series_last_t_ = t.t_s;
        }
      }
      if (!tel.empty()) {
        latest_ = tel.back();
        latest_wall_s_ = now;
        offset_wall_s_ = now - tel.back().t_s;
        offset_known_ = true;
      }
      for (const auto& e : evs) {
        on_event(e);
        out.push_back(dump(json{{"type", "event"}, {"event", event_json(events_.back())}}));
      }
      if (trials_changed_) {
        trials_changed_ = false;
        out.push_back(dump(json{{"type", "trials"}, {"trials", trials_json_locked()["trials"]}}));
      }
      json sj = status_json_locked();
      json cmp = sj;  // changes of the daemon's status or of its presence
      cmp.erase("telemetry");
      cmp.erase("telemetry_age_s");
      std::string d = dump(cmp);
      if (d != last_status) {
        last_status = std::move(d);
        out.push_back(dump(json{{"type", "status"}, {"status", sj}}));
      }
      if (Clock::now() - last_push >= std::chrono::milliseconds(50)) {
        last_push = Clock::now();
        if (!series_.empty() && latest_) {
          json s = {{"t_s", json::array()},
                    {"force_des_N", json::array()},
                    {"force_measured_N", json::array()},
                    {"r_stance", json::array()},
                    {"ur_stance", json::array()}};
          for (const auto& v : series_) {
            s["t_s"].push_back(v[0]);
            s["force_des_N"].push_back(v[1]);
            s["force_measured_N"].push_back(std::isfinite(v[2]) ? json(v[2]) : json(nullptr));
            s["r_stance"].push_back(v[3] != 0.0);
            s["ur_stance"].push_back(v[4] != 0.0);
          }
          series_.clear();
          out.push_back(dump(json{{"type", "telemetry"}, {"latest", telemetry_json(*latest_)}, {"series", s}}));
        }
      }
    }
    for (const auto& m : out) broadcast_(m);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace gpt::console
