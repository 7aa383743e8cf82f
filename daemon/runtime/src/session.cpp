// The one closed-loop tick; see gpt/runtime/session.hpp.
#include "gpt/runtime/session.hpp"

#include <stdexcept>
#include <utility>

namespace gpt::runtime {

namespace {
/// An accepted command as the simulated person perceives it.
bool cue_of(core::CommandKind k, OperatorCue& out) noexcept {
  switch (k) {
    case core::CommandKind::kStart: out = OperatorCue::kStart; return true;
    case core::CommandKind::kStop: out = OperatorCue::kStop; return true;
    case core::CommandKind::kReel: out = OperatorCue::kReel; return true;
    case core::CommandKind::kManualReelStart: out = OperatorCue::kManualReelStart; return true;
    case core::CommandKind::kManualReelStop: out = OperatorCue::kManualReelStop; return true;
    default: return false;
  }
}

/// The end cause a state change's reason bits name (kNone: not an end).
TrialEnd end_of(std::uint32_t reason) noexcept {
  switch (reason) {
    case core::kReasonStopRelease: return TrialEnd::kStop;
    case core::kReasonCalibrationDone: return TrialEnd::kCalibrationDone;
    case core::kReasonCalibrationForce: return TrialEnd::kForceLimit;
    case core::kReasonDeviceFault: return TrialEnd::kFault;
    default: return TrialEnd::kNone;
  }
}
}  // namespace

Session::Session(DeviceSet& devices, core::Controller& controller, std::vector<ScriptEntry> script, SimLink* sim,
                 CommandMailbox* mailbox)
    : devices_(devices), ctl_(controller), script_(std::move(script)), sim_(sim), mailbox_(mailbox) {
  for (std::size_t i = 1; i < script_.size(); ++i) {
    if (script_[i].t_s < script_[i - 1].t_s) throw std::invalid_argument("script must be sorted by t_s");
  }
}

// [control thread]
void Session::fill_truth() noexcept {
  if (sim_ != nullptr) {
    sim_->truth(sample_.truth);
  } else {
    sample_.truth = GroundTruth{};
  }
}

// [control thread]
TelemetrySample& Session::tick(std::uint64_t tick, double t_s, double dt_s) noexcept {
  TelemetrySample& s = sample_;
  const BackendStatus rs = devices_.read(t_s, frame_);
  s.devices = devices_.counters();

  // One command per step: the scenario script first (deterministic in
  // virtual time), then the operator mailbox.
  core::OperatorCommand cmd{};
  const ScriptEntry* from_script = nullptr;
  if (script_next_ < script_.size() && script_[script_next_].t_s <= t_s + 1e-9) {
    from_script = &script_[script_next_++];
    cmd = from_script->cmd;
  } else if (mailbox_ != nullptr) {
    if (!mailbox_->poll(cmd)) cmd = core::OperatorCommand{};
  }

  const core::ControlOutput& out = ctl_.step(frame_, cmd, dt_s);
  const ActuatorCommand act = ctl_.actuator_command();
  const BackendStatus ws = devices_.write(act);
  devices_.set_consent(out.state == core::State::kIdle);
  if (rs != BackendStatus::kOk || ws != BackendStatus::kOk) ++device_errors_;

  std::uint32_t flags = extra_flags_;
  for (int i = 0; i < out.n_events; ++i) {
    const core::Event& e = out.events[i];
    const bool verdict = e.kind == core::EventKind::kCommandRejected || e.kind == core::EventKind::kCommandAccepted;
    if (from_script != nullptr && verdict && e.seq == cmd.seq) {
      const bool rejected = e.kind == core::EventKind::kCommandRejected;
      if (rejected != from_script->expect_rejected && script_mismatches_++ == 0)
        first_script_mismatch_ = {t_s, script_next_ - 1, cmd.kind,
                                  rejected ? static_cast<core::RejectReason>(e.b) : core::RejectReason::kNone,
                                  from_script->expect_rejected};
    }
    if (e.kind == core::EventKind::kStateChanged && in_trial_ && trial_end_ == TrialEnd::kNone)
      trial_end_ = end_of(e.bits);
    if (e.kind != core::EventKind::kCommandAccepted) continue;
    const auto kind = static_cast<core::CommandKind>(e.a);
    if (kind == core::CommandKind::kStart) {
      ++trial_;
      in_trial_ = true;
      trial_end_ = TrialEnd::kNone;
      flags |= kSampleTrialBegin;
    } else if (kind == core::CommandKind::kStop && in_trial_ && trial_end_ == TrialEnd::kNone) {
      trial_end_ = TrialEnd::kStop;
    }
    OperatorCue cue{};
    if (sim_ != nullptr && cue_of(kind, cue)) sim_->cue(cue, t_s);
  }
  if (in_trial_) flags |= kSampleInTrial;
  s.trial_end = TrialEnd::kNone;
  if (in_trial_ && out.state == core::State::kIdle) {
    flags |= kSampleTrialEnd;
    in_trial_ = false;  // this Idle row closes the trial
    // Back in Idle with no cause named (a stalled loop, a device lost with
    // the brake off): a fault if one is raised, else the operator's Stop.
    if (trial_end_ == TrialEnd::kNone) trial_end_ = out.faults != 0 ? TrialEnd::kFault : TrialEnd::kStop;
    s.trial_end = trial_end_;
  }
  if (ctl_.calibrating()) flags |= kSampleCalibrating;
  if (rs != BackendStatus::kOk || ws != BackendStatus::kOk) flags |= kSampleBackendError;
  const bool display = ctl_.params().profile == core::DeviceProfile::kForceDisplay;
  if (display) flags |= kSampleHaptic;

  s.tick = tick;
  s.t_s = t_s;
  s.dt_s = dt_s;
  s.state = out.state;
  s.r_on = out.gait.r_on;
  s.ur_on = out.gait.ur_on;
  s.link_ok = out.gait.link_ok;
  s.switches = out.switches;
  s.link_age_s = out.gait.link_age_s;
  s.theta_rad = out.theta_rad;
  s.omega_rad_s = out.omega_rad_s;
  s.force_des_N = out.force_des_N;
  s.brake_cmd_A = act.brake_current_A;
  s.motor_cmd_A = act.motor_current_A;
  s.faults = out.faults;
  s.limits = out.limits;
  s.read_status = rs;
  s.write_status = ws;
  const int n = out.n_events < core::kMaxEventsPerStep ? out.n_events : core::kMaxEventsPerStep;
  s.n_events = static_cast<std::uint8_t>(n);
  for (int i = 0; i < n; ++i) s.events[i] = out.events[i];
  s.events_dropped = out.events_dropped;
  s.flags = flags;
  s.trial = trial_;
  // The values in force (SetParam changes them), not the configured defaults.
  static_cast<core::OperatorSettings&>(s.op) = ctl_.operator_settings();
  s.op.subject = ctl_.trial_subject();
  s.haptic = ctl_.haptic();
  s.frame = frame_;
  fill_truth();
  return s;
}

// [control thread]
TelemetrySample& Session::finish(std::uint64_t tick, double t_s, bool shutdown) noexcept {
  const BackendStatus ws = devices_.write(ActuatorCommand{});  // brake 0, motor 0 first
  TelemetrySample& s = sample_;
  s.tick = tick;
  s.t_s = t_s;
  s.brake_cmd_A = 0.0;
  s.motor_cmd_A = 0.0;
  s.force_des_N = 0.0;
  s.n_events = 0;
  s.events_dropped = 0;
  s.write_status = ws;
  std::uint32_t flags = extra_flags_ | kSampleFinal;
  if (shutdown) flags |= kSampleShutdown;
  if (ctl_.params().profile == core::DeviceProfile::kForceDisplay) flags |= kSampleHaptic;
  if (in_trial_) flags |= kSampleInTrial | kSampleTrialEnd;
  in_trial_ = false;
  s.trial_end = TrialEnd::kNone;  // the run ended it (kSampleFinal says so)
  s.flags = flags;
  fill_truth();
  return s;
}

}  // namespace gpt::runtime
