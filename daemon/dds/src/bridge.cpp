// bridge.cpp — gpt::dds::Bridge: telemetry/events/status publisher and the
// command validator/forwarder. Runs on two non-real-time threads;
// the control thread only pushes into the TelemetryRing and pops from the
// CommandRing (DESIGN §3).
#include "gpt/dds/bridge.hpp"

#include <dds/dds.h>
#include <dds/version.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>
#include <random>

#include "gpt/core/brake_controller.hpp"
#include "gpt/core/command_check.hpp"
#include "gpt/dds/qos.hpp"

namespace gpt::dds {

namespace {

bool finite_all(const gpt_dds_Command& c) noexcept {
  return std::isfinite(c.force_N) && std::isfinite(c.value) && std::isfinite(c.stiffness_N_m) &&
         std::isfinite(c.damping_Ns_m);
}

/// Sender must be a non-empty, terminated, printable-ASCII string.
bool sender_ok(const char (&s)[49]) noexcept {
  const void* nul = std::memchr(s, '\0', sizeof s);
  if (nul == nullptr || s[0] == '\0') return false;
  for (const char* p = s; *p != '\0'; ++p) {
    const auto ch = static_cast<unsigned char>(*p);
    if (ch < 0x20 || ch > 0x7e) return false;
  }
  return true;
}

/// A printable copy of a possibly hostile sender field (for the reject event).
void sanitize_sender(const char (&in)[49], char (&out)[49]) noexcept {
  std::size_t n = 0;
  for (std::size_t i = 0; i < sizeof in - 1 && in[i] != '\0'; ++i) {
    const auto ch = static_cast<unsigned char>(in[i]);
    out[n++] = (ch >= 0x20 && ch <= 0x7e) ? static_cast<char>(ch) : '?';
  }
  out[n] = '\0';
}

std::string random_id() {
  std::random_device rd;
  const std::uint64_t v = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace

// ---------------------------------------------------------------- validation

bool command_allowed(core::CommandKind k, core::State s) noexcept { return core::command_allowed_in(k, s); }

core::OperatorCommand to_core(const gpt_dds_Command& c, core::DeviceProfile profile) noexcept {
  core::OperatorCommand oc{};
  oc.kind = static_cast<core::CommandKind>(c.kind);
  // Only the fields of this kind are copied; the rest stay zero.
  if (oc.kind == core::CommandKind::kStart) {
    oc.subject = c.subject;
    oc.force_N = c.force_N;
    if (profile == core::DeviceProfile::kForceDisplay) {
      oc.haptic = static_cast<core::HapticKind>(c.haptic);
      oc.stiffness_N_m = c.stiffness_N_m;
      oc.damping_Ns_m = c.damping_Ns_m;
    }
  } else if (oc.kind == core::CommandKind::kSetParam) {
    oc.param = static_cast<core::ParamId>(c.param);
    oc.value = c.value;
  }
  return oc;
}

CommandValidator::CommandValidator(const core::Params& params) noexcept : params_(params) {}

Reason precheck_command(const gpt_dds_Command& c, const gpt_dds_Status* status) noexcept {
  using core::CommandKind;
  if (c.kind < static_cast<std::uint8_t>(CommandKind::kStart) || c.kind > static_cast<std::uint8_t>(CommandKind::kSetParam))
    return Reason::kUnknownCommand;
  const bool display = status == nullptr || std::strncmp(status->device_profile, "force_display", 13) == 0;
  core::Params p = display ? core::force_display_defaults() : core::Params{};
  p.supervisor.max_force_N = status != nullptr ? status->max_force_N : std::numeric_limits<double>::max();
  p.control_rate_Hz = status != nullptr ? status->control_rate_Hz : std::numeric_limits<double>::max();
  if (c.kind == static_cast<std::uint8_t>(CommandKind::kSetParam) && c.param == kParamTelemetryRate_Hz) {
    if (!std::isfinite(c.value)) return Reason::kNotFinite;
    return (c.value >= 1.0 && c.value <= p.control_rate_Hz) ? Reason::kNone : Reason::kOutOfRange;
  }
  if (!finite_all(c)) return Reason::kNotFinite;
  return static_cast<Reason>(core::check_command_fields(to_core(c, p.profile), p));
}

Reason CommandValidator::check_fields(const gpt_dds_Command& c, const core::State* state) const noexcept {
  using core::CommandKind;
  if (!sender_ok(c.sender) || c.seq == 0) return Reason::kMalformed;
  if (c.kind < static_cast<std::uint8_t>(CommandKind::kStart) || c.kind > static_cast<std::uint8_t>(CommandKind::kSetParam))
    return Reason::kUnknownCommand;
  const auto kind = static_cast<CommandKind>(c.kind);
  if (kind == CommandKind::kSetParam && c.param == kParamTelemetryRate_Hz) {
    // Bridge-local: the decimated telemetry rate, 1 Hz .. the control rate.
    if (!std::isfinite(c.value)) return Reason::kNotFinite;
    return (c.value >= 1.0 && c.value <= params_.control_rate_Hz) ? Reason::kNone : Reason::kOutOfRange;
  }
  if (!finite_all(c)) return Reason::kNotFinite;
  // The core's own rules (gpt/core/command_check.hpp) against the latest known state.
  const core::OperatorCommand oc = to_core(c, params_.profile);
  const core::RejectReason why =
      state != nullptr ? core::check_command(oc, *state, params_) : core::check_command_fields(oc, params_);
  return static_cast<Reason>(why);
}

Reason CommandValidator::check_seq(const gpt_dds_Command& c, std::uint64_t source) noexcept {
  SenderSeq* slot = nullptr;
  SenderSeq* free_slot = nullptr;
  std::size_t names_of_source = 0;
  for (auto& s : senders_) {
    if (!s.used) {
      if (free_slot == nullptr) free_slot = &s;
      continue;
    }
    if (s.source != source) continue;
    ++names_of_source;
    if (std::strncmp(s.name, c.sender, sizeof s.name) == 0) {
      slot = &s;
      break;
    }
  }
  if (slot != nullptr) {
    if (c.seq == slot->last_seq) return Reason::kDuplicateSeq;
    if (c.seq < slot->last_seq) return Reason::kStaleSeq;
    slot->last_seq = c.seq;
    return Reason::kNone;
  }
  // A new sender name: nobody is forgotten to make room for it.
  if (free_slot == nullptr || names_of_source >= kMaxNamesPerSource) return Reason::kTooMany;
  std::memset(free_slot->name, 0, sizeof free_slot->name);
  std::memcpy(free_slot->name, c.sender, sizeof free_slot->name - 1);
  free_slot->source = source;
  free_slot->last_seq = c.seq;
  free_slot->used = true;
  return Reason::kNone;
}

Reason CommandValidator::take_token(std::uint64_t source, double now_s) noexcept {
  Bucket* b = nullptr;
  Bucket* free_b = nullptr;
  for (auto& k : buckets_) {
    if (k.used && k.source == source) {
      b = &k;
      break;
    }
    if (!k.used && free_b == nullptr) free_b = &k;
  }
  if (b == nullptr) {  // a new source starts with a full bucket
    if (free_b == nullptr) return Reason::kTooMany;
    b = free_b;
    b->used = true;
    b->source = source;
    b->tokens = kBurst;
    b->t_s = now_s;
  }
  b->tokens = std::min(kBurst, b->tokens + std::max(0.0, now_s - b->t_s) * kRate_Hz);
  b->t_s = now_s;
  if (b->tokens < 1.0) return Reason::kRateLimited;
  b->tokens -= 1.0;
  return Reason::kNone;
}

void CommandValidator::forget(std::uint64_t source) noexcept {
  for (auto& s : senders_)
    if (s.used && s.source == source) s = SenderSeq{};
  for (auto& k : buckets_)
    if (k.used && k.source == source) k = Bucket{};
}

std::size_t CommandValidator::senders_in_use() const noexcept {
  std::size_t n = 0;
  for (const auto& s : senders_) n += s.used ? 1 : 0;
  return n;
}

Reason CommandValidator::check(const gpt_dds_Command& c, core::State state, std::uint64_t source, double now_s,
                               bool judge_state) noexcept {
  if (!sender_ok(c.sender) || c.seq == 0) return Reason::kMalformed;
  const Reason s = check_seq(c, source);
  if (s != Reason::kNone) return s;
  const bool stop_lane = c.kind == static_cast<std::uint8_t>(core::CommandKind::kStop) ||
                         c.kind == static_cast<std::uint8_t>(core::CommandKind::kManualReelStop);
  const Reason f = check_fields(c, judge_state ? &state : nullptr);
  // Only commands that would reach the control thread spend the source's
  // tokens: invalid ones are answered here and go no further.
  if (f == Reason::kNone && now_s >= 0.0 && !stop_lane) return take_token(source, now_s);
  return f;
}

// -------------------------------------------------------------------- bridge

struct Bridge::Impl {
  struct Pending {
    std::uint32_t internal_seq = 0;
    std::uint32_t seq = 0;
    std::uint8_t kind = 0;
    char sender[49] = {};
    std::uint64_t source = 0;  ///< the sending participant (Peer::source)
    char from[49] = {};        ///< its authenticated identity ("" = security off)
    bool in_stop_lane = false;
    bool used = false;
  };
  static constexpr std::size_t kPending = 128;
  static constexpr int kTakeBatch = 16;

  /// One sending participant: who it is, and its queue of ordinary commands.
  static constexpr std::size_t kPeers = CommandValidator::kMaxSources;
  static constexpr std::size_t kPeerQueue = 64;
  struct Peer {
    bool used = false;
    std::uint8_t guid[16] = {};
    std::uint64_t source = 0;  ///< the validator's number for it; never reused
    char name[49] = {};        ///< authenticated identity, or "guid:<32 hex digits>"
    bool may_command = true;   ///< security on: an operator console identity
    gpt_dds_Command q[kPeerQueue];
    std::size_t head = 0, count = 0;
  };
  /// Publication handle → peer, for the writers seen (both command topics).
  static constexpr std::size_t kWriterRefs = 256;
  struct WriterRef {
    dds_instance_handle_t handle = 0;
    dds_entity_t reader = 0;
    int peer = -1;
  };

  BridgeOptions opt;
  runtime::TelemetryRing& tel_in;
  runtime::CommandRing& cmd_out;
  runtime::CommandRing* stop_out;  ///< Stop/ManualReelStop lane, or nullptr
  CommandValidator validator;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();

  Entity domain;  ///< the daemon's own domain (opt.dds_config), or none
  Entity participant;
  dds_entity_t tel_writer = 0, ev_writer = 0, st_writer = 0, cmd_reader = 0, stop_reader = 0;
  dds_entity_t waitset = 0, guard = 0, readcond = 0, stopcond = 0;

  // command-thread state
  std::unique_ptr<Peer[]> peers{new Peer[kPeers]};
  WriterRef writer_refs[kWriterRefs];
  std::uint64_t next_source = 1;
  std::size_t rr = 0;  ///< round-robin start
  std::chrono::steady_clock::time_point last_sweep{};

  std::thread pub_thread, cmd_thread;
  std::atomic<bool> stop_req{false};
  bool started = false, stopped = false;

  std::atomic<std::uint8_t> state{0};
  std::atomic<std::uint32_t> cur_trial{0};
  std::atomic<double> last_t_s{0.0};
  std::atomic<double> rate_Hz{100.0};

  std::mutex ev_mu;  // event id order == write order
  std::uint64_t event_id = 0;

  std::mutex st_mu;  // status sample
  gpt_dds_Status status{};

  std::mutex pend_mu;  // internal seq → (sender, seq)
  Pending pending[kPending];
  std::size_t pend_next = 0;
  std::uint32_t internal_counter = 0;  // command thread only
  std::chrono::steady_clock::time_point last_reject_status{};  // command thread only
  bool reject_status_due = false;                              // command thread only

  // publisher-thread state
  bool have_published = false;
  std::uint64_t next_tick = 0;
  std::uint8_t last_pub_state = 0xff;
  gpt_dds_Telemetry tel{};

  std::atomic<std::uint64_t> c_tel_in{0}, c_tel_pub{0}, c_ev_pub{0}, c_cmd_rx{0}, c_cmd_posted{0}, c_rej_bridge{0},
      c_acks{0}, c_write_err{0}, c_accepted{0}, c_rejected{0}, c_stops{0};

  Impl(const BridgeOptions& o, runtime::TelemetryRing& t, runtime::CommandRing& c, runtime::CommandRing* s)
      : opt(o), tel_in(t), cmd_out(c), stop_out(s), validator(o.params) {}

  // ---- writing helpers (non-real-time threads) ----
  void write_event(gpt_dds_Event& ev) {
    std::lock_guard<std::mutex> lk(ev_mu);
    set_string(ev.daemon_id, opt.daemon_id);
    ev.id = ++event_id;
    if (dds_write(ev_writer, &ev) < 0) {
      c_write_err.fetch_add(1, std::memory_order_relaxed);
    } else {
      c_ev_pub.fetch_add(1, std::memory_order_relaxed);
    }
  }

  void write_status_locked() {
    status.telemetry_rate_Hz = rate_Hz.load();
    status.commands_accepted = c_accepted.load();
    status.commands_rejected = c_rejected.load();
    if (dds_write(st_writer, &status) < 0) c_write_err.fetch_add(1, std::memory_order_relaxed);
  }

  void publish_status() {
    std::lock_guard<std::mutex> lk(st_mu);
    write_status_locked();
  }

  // ---- command acknowledgements ----
  void ack_event(bool accepted, const char* sender, std::uint32_t seq, std::uint8_t kind, std::uint8_t reason,
                 double t_s, const char* detail) {
    gpt_dds_Event ev{};
    ev.t_s = t_s;
    ev.kind = static_cast<std::uint8_t>(accepted ? EventKind::kCommandAccepted : EventKind::kCommandRejected);
    ev.a = kind;
    ev.b = reason;
    ev.seq = seq;
    ev.trial = cur_trial.load(std::memory_order_relaxed);
    std::snprintf(ev.sender, sizeof ev.sender, "%s", sender);
    if (accepted) {
      std::snprintf(ev.text, sizeof ev.text, "%s accepted%s%s", command_name(kind), detail[0] ? ": " : "", detail);
    } else {
      std::snprintf(ev.text, sizeof ev.text, "%s rejected: %s%s%s", command_name(kind), reason_name(reason),
                    detail[0] ? " " : "", detail);
    }
    (accepted ? c_accepted : c_rejected).fetch_add(1, std::memory_order_relaxed);
    write_event(ev);
  }

  bool take_pending(std::uint32_t internal_seq, std::uint8_t kind, Pending& out) {
    std::lock_guard<std::mutex> lk(pend_mu);
    for (auto& p : pending) {
      if (p.used && p.internal_seq == internal_seq && p.kind == kind) {
        out = p;
        p.used = false;
        return true;
      }
    }
    return false;
  }

  /// Does `writer` have a command in the ordinary ring that the core has not answered yet?
  bool source_has_queued(std::uint64_t source) {
    std::lock_guard<std::mutex> lk(pend_mu);
    for (const auto& p : pending)
      if (p.used && p.source == source && !p.in_stop_lane) return true;
    return false;
  }

  bool source_has_pending(std::uint64_t source) {
    std::lock_guard<std::mutex> lk(pend_mu);
    for (const auto& p : pending)
      if (p.used && p.source == source) return true;
    return false;
  }

  void add_pending(std::uint32_t internal_seq, const gpt_dds_Command& c, std::uint64_t source, bool in_stop_lane,
                   const char* from) {
    std::lock_guard<std::mutex> lk(pend_mu);
    Pending* slot = nullptr;
    for (auto& p : pending)
      if (!p.used) {
        slot = &p;
        break;
      }
    if (slot == nullptr) {  // full: overwrite the oldest insertion (its ack is long overdue)
      slot = &pending[pend_next];
      pend_next = (pend_next + 1) % kPending;
    }
    slot->internal_seq = internal_seq;
    slot->seq = c.seq;
    slot->kind = c.kind;
    std::memcpy(slot->sender, c.sender, sizeof slot->sender);
    slot->sender[sizeof slot->sender - 1] = '\0';
    slot->source = source;
    std::snprintf(slot->from, sizeof slot->from, "%s", from);
    slot->in_stop_lane = in_stop_lane;
    slot->used = true;
  }

  void drop_pending(std::uint32_t internal_seq) {
    std::lock_guard<std::mutex> lk(pend_mu);
    for (auto& p : pending)
      if (p.used && p.internal_seq == internal_seq) p.used = false;
  }

  // ---- publisher thread ----
  void core_event(const runtime::TelemetrySample& s, const core::Event& e) {
    const auto kind = static_cast<std::uint8_t>(e.kind);
    if (e.kind == core::EventKind::kCommandAccepted || e.kind == core::EventKind::kCommandRejected) {
      const bool accepted = e.kind == core::EventKind::kCommandAccepted;
      Pending p;
      char detail[128] = "";
      if (!accepted && e.b == static_cast<std::uint8_t>(core::RejectReason::kNotAllowedInState))
        std::snprintf(detail, sizeof detail, "(%s)", state_name(static_cast<std::uint8_t>(s.state)));
      if ((e.seq & ~kInternalSeqMask) == kInternalSeqTag && take_pending(e.seq, e.a, p)) {
        c_acks.fetch_add(1, std::memory_order_relaxed);
        if (p.from[0] != '\0') {
          const std::size_t n = std::strlen(detail);
          std::snprintf(detail + n, sizeof detail - n, "%s[from %s]", n > 0 ? " " : "", p.from);
        }
        ack_event(accepted, p.sender, p.seq, e.a, e.b, e.t_s, detail);
      } else {
        ack_event(accepted, "", e.seq, e.a, e.b, e.t_s, detail);  // another producer (script, console)
      }
      return;
    }
    gpt_dds_Event ev{};
    ev.t_s = e.t_s;
    ev.kind = kind;
    ev.side = static_cast<std::uint8_t>(e.side);
    ev.a = e.a;
    ev.b = e.b;
    ev.bits = e.bits;
    ev.seq = e.seq;
    ev.trial = s.trial;
    const char* side = e.side == core::Side::kResisted ? "resisted" : "unresisted";
    switch (e.kind) {
      case core::EventKind::kStateChanged:
        if (e.bits != core::kReasonNone) {
          std::snprintf(ev.text, sizeof ev.text, "%s -> %s (%s)", state_name(e.a), state_name(e.b),
                        core::transition_reason_name(e.bits));
        } else {
          std::snprintf(ev.text, sizeof ev.text, "%s -> %s", state_name(e.a), state_name(e.b));
        }
        break;
      case core::EventKind::kHeelStrike: std::snprintf(ev.text, sizeof ev.text, "heel strike (%s)", side); break;
      case core::EventKind::kToeOff: std::snprintf(ev.text, sizeof ev.text, "toe off (%s)", side); break;
      case core::EventKind::kFaultRaised:
      case core::EventKind::kFaultCleared: {
        int n = std::snprintf(ev.text, sizeof ev.text, "faults %s 0x%x (",
                              e.kind == core::EventKind::kFaultRaised ? "raised" : "cleared", e.bits);
        for (int b = 0; b < 32 && n > 0 && static_cast<std::size_t>(n) < sizeof ev.text; ++b) {
          if ((e.bits & (1u << b)) == 0) continue;
          const bool first = (e.bits & ((1u << b) - 1u)) == 0;
          n += std::snprintf(ev.text + n, sizeof ev.text - static_cast<std::size_t>(n), "%s%s", first ? "" : ",",
                             core::fault_name(1u << b));
        }
        if (n > 0 && static_cast<std::size_t>(n) < sizeof ev.text)
          n += std::snprintf(ev.text + n, sizeof ev.text - static_cast<std::size_t>(n), ")");
        if (e.kind == core::EventKind::kFaultRaised && e.seq != 0 && n > 0 &&
            static_cast<std::size_t>(n) < sizeof ev.text) {
          char names[64];
          core::switch_names(static_cast<std::uint16_t>(e.seq), names, sizeof names);
          std::snprintf(ev.text + n, sizeof ev.text - static_cast<std::size_t>(n), " switches %s", names);
        }
        break;
      }
      case core::EventKind::kWarning:
        if (e.a == static_cast<std::uint8_t>(core::WarningCode::kForceBelowMinimum)) {
          std::snprintf(ev.text, sizeof ev.text, "warning: force below the smallest controllable force %.2f N (brake dead zone)",
                        static_cast<double>(e.bits) / 1000.0);
        } else {
          std::snprintf(ev.text, sizeof ev.text, "warning: %s", core::warning_words(e.a));
        }
        break;
      default: break;
    }
    write_event(ev);
  }

  void fill_telemetry(const runtime::TelemetrySample& s) {
    gpt_dds_Telemetry& t = tel;
    t.tick = s.tick;
    t.t_s = s.t_s;
    t.state = static_cast<std::uint8_t>(s.state);
    t.r_stance = s.r_on;
    t.ur_stance = s.ur_on;
    t.link_ok = s.link_ok;
    t.switches = s.switches;
    t.link_age_s = s.link_age_s;
    t.theta_rad = s.theta_rad;
    t.omega_rad_s = s.omega_rad_s;
    t.force_des_N = s.force_des_N;
    t.brake_cmd_A = s.brake_cmd_A;
    t.motor_cmd_A = s.motor_cmd_A;
    t.faults = s.faults;
    t.limits = s.limits;
    t.read_status = static_cast<std::uint8_t>(s.read_status);
    t.write_status = static_cast<std::uint8_t>(s.write_status);
    t.flags = s.flags;
    t.trial = s.trial;
    t.subject = s.op.subject;
    t.trial_force_N = s.op.force_N;
    t.ramp_time_s = s.op.ramp_time_s;
    t.reel_speed_rad_s = s.op.reel_speed_rad_s;
    t.reel_tau0_Nm = s.op.reel_tau0_Nm;
    t.friction_comp_Nm = s.op.friction_comp_Nm;
    t.walking_angle_rad = s.op.walking_angle_rad;
    t.haptic = (s.flags & runtime::kSampleHaptic) != 0 ? static_cast<std::int16_t>(s.haptic) : std::int16_t{-1};
    t.sensors = static_cast<std::uint8_t>((s.frame.load_cell_stamp_s >= 0.0 ? 1 : 0) |
                                          (s.frame.sonar_stamp_s >= 0.0 ? 2 : 0) |
                                          (s.frame.encoder_stamp_s >= 0.0 ? 4 : 0));
    t.load_cell_N = s.frame.load_cell_N;
    t.sonar_m = s.frame.sonar_m;
    t.encoder_counts = s.frame.encoder_counts;
    t.latency_p50_s = s.loop.latency.p50_s;
    t.latency_p99_s = s.loop.latency.p99_s;
    t.latency_max_s = s.loop.latency.max_s;
    t.exec_p50_s = s.loop.exec.p50_s;
    t.exec_p99_s = s.loop.exec.p99_s;
    t.exec_max_s = s.loop.exec.max_s;
    t.run_max_latency_s = s.loop.max_latency_s;
    t.overruns = s.loop.overruns;
    t.missed_cycles = s.loop.missed_cycles;
    t.degraded = s.degraded();
    t.telemetry_drops = tel_in.dropped();
    t.dev_frames = s.devices.frames;
    t.dev_bad_frames = s.devices.bad_frames;
    t.dev_gaps = s.devices.gaps;
    t.dev_reconnects = s.devices.reconnects;
    t.truth_valid = s.truth.valid;
    t.true_tension_N = s.truth.tension_N;
    t.true_pelvis_x_m = s.truth.pelvis_x_m;
    t.true_pelvis_v_m_s = s.truth.pelvis_v_m_s;
    t.true_r_contact = s.truth.r_contact;
    t.true_ur_contact = s.truth.ur_contact;
    t.true_grf_r_N = s.truth.grf_r_N;
    t.true_grf_ur_N = s.truth.grf_ur_N;
    t.true_brake_torque_Nm = s.truth.brake_torque_Nm;
    t.true_motor_torque_Nm = s.truth.motor_torque_Nm;
  }

  void process(const runtime::TelemetrySample& s) {
    c_tel_in.fetch_add(1, std::memory_order_relaxed);
    state.store(static_cast<std::uint8_t>(s.state), std::memory_order_release);
    cur_trial.store(s.trial, std::memory_order_relaxed);
    last_t_s.store(s.t_s, std::memory_order_relaxed);

    const int n = s.n_events < core::kMaxEventsPerStep ? s.n_events : core::kMaxEventsPerStep;
    for (int i = 0; i < n; ++i) core_event(s, s.events[i]);
    if (s.events_dropped > 0) {
      gpt_dds_Event ev{};
      ev.t_s = s.t_s;
      ev.kind = static_cast<std::uint8_t>(EventKind::kEventsDropped);
      ev.bits = s.events_dropped;
      ev.trial = s.trial;
      std::snprintf(ev.text, sizeof ev.text, "%u events dropped in the control core", s.events_dropped);
      write_event(ev);
    }

    // Decimation by tick number: every N-th control tick (N = control rate /
    // telemetry rate); state changes and the final sample always go out.
    const double rate = rate_Hz.load(std::memory_order_relaxed);
    const auto every = static_cast<std::uint64_t>(
        std::max(1.0, std::round(opt.params.control_rate_Hz / (rate > 0.0 ? rate : 1.0))));
    const auto st = static_cast<std::uint8_t>(s.state);
    if (!have_published || s.tick >= next_tick || st != last_pub_state || (s.flags & runtime::kSampleFinal) != 0) {
      fill_telemetry(s);
      if (dds_write(tel_writer, &tel) < 0) {
        c_write_err.fetch_add(1, std::memory_order_relaxed);
      } else {
        c_tel_pub.fetch_add(1, std::memory_order_relaxed);
      }
      have_published = true;
      last_pub_state = st;
      next_tick = (s.tick / every + 1) * every;
    }

    // Status on change.
    std::lock_guard<std::mutex> lk(st_mu);
    const bool in_trial = s.in_trial();
    const bool degraded = s.degraded() || opt.degraded;
    if (status.state != st || status.faults != s.faults || status.trial != s.trial || status.in_trial != in_trial ||
        status.degraded != degraded) {
      status.state = st;
      status.faults = s.faults;
      status.trial = s.trial;
      status.in_trial = in_trial;
      status.degraded = degraded;
      write_status_locked();
    }
  }

  void publisher_loop() {
    runtime::TelemetrySample s;
    const auto nap = std::chrono::duration<double>(opt.poll_period_s > 0.0 ? opt.poll_period_s : 0.0005);
    for (;;) {
      bool any = false;
      while (tel_in.try_pop(s)) {
        any = true;
        process(s);
      }
      if (stop_req.load(std::memory_order_acquire)) {
        while (tel_in.try_pop(s)) process(s);
        break;
      }
      if (!any) std::this_thread::sleep_for(nap);
    }
  }

  // ---- command thread ----
  static bool stop_kind(std::uint8_t k) noexcept {
    return k == static_cast<std::uint8_t>(core::CommandKind::kStop) ||
           k == static_cast<std::uint8_t>(core::CommandKind::kManualReelStop);
  }

  /// The peer that wrote through publication `h` (seen on `reader`): its
  /// participant GUID from the matched-publication data, named by the
  /// identity table when security is on. -1 with `why` when there is none.
  int resolve(dds_instance_handle_t h, dds_entity_t reader, Reason& why) {
    for (const auto& w : writer_refs)
      if (w.peer >= 0 && w.handle == h) return w.peer;
    std::uint8_t guid[16] = {};
    dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, h);
    if (ep != nullptr) {
      std::memcpy(guid, ep->participant_key.v, sizeof guid);
      dds_builtintopic_free_endpoint(ep);
    } else if (opt.identities) {
      why = Reason::kNotAuthorized;  // a writer we cannot tie to an authenticated participant
      return -1;
    } else {
      std::memcpy(guid, &h, sizeof h);  // unsecured: the writer alone
    }
    int pi = -1, free_pi = -1;
    for (std::size_t i = 0; i < kPeers; ++i) {
      if (peers[i].used && std::memcmp(peers[i].guid, guid, sizeof guid) == 0) {
        pi = static_cast<int>(i);
        break;
      }
      if (!peers[i].used && free_pi < 0) free_pi = static_cast<int>(i);
    }
    if (pi < 0) {
      if (free_pi < 0) {
        why = Reason::kTooMany;
        return -1;
      }
      pi = free_pi;
      Peer& p = peers[static_cast<std::size_t>(pi)];
      p.used = true;
      std::memcpy(p.guid, guid, sizeof guid);
      p.source = next_source++;
      p.head = p.count = 0;
      const Identity* id = opt.identities ? opt.identities->lookup(guid) : nullptr;
      if (id != nullptr) {
        set_string(p.name, id->name);
        p.may_command = id->role == Role::kConsole;
      } else {
        char hex[33];
        for (int k = 0; k < 16; ++k) std::snprintf(hex + 2 * k, 3, "%02x", guid[k]);
        std::snprintf(p.name, sizeof p.name, "%s:%s", opt.identities ? "unknown" : "guid", hex);
        p.may_command = !opt.identities;
      }
    }
    for (auto& w : writer_refs)
      if (w.peer < 0) {
        w.handle = h;
        w.reader = reader;
        w.peer = pi;
        break;
      }
    return pi;
  }

  /// Forget writers that are no longer matched and peers that have none
  /// left, nothing queued and nothing in flight (about once a second). A
  /// peer counts as alive while any writer matched to either command reader
  /// belongs to its participant, cached or not.
  void sweep() {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_sweep < std::chrono::seconds(1)) return;
    last_sweep = now;
    bool alive[kPeers] = {};
    static constexpr std::size_t kMatched = 1024;
    std::unique_ptr<dds_instance_handle_t[]> handles(new dds_instance_handle_t[kMatched]);
    for (const dds_entity_t rd : {cmd_reader, stop_reader}) {
      const dds_return_t n = dds_get_matched_publications(rd, handles.get(), kMatched);
      if (n < 0) return;  // cannot tell: forget nobody
      if (static_cast<std::size_t>(n) > kMatched) return;
      for (dds_return_t i = 0; i < n; ++i) {
        dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(rd, handles[static_cast<std::size_t>(i)]);
        std::uint8_t guid[16] = {};
        if (ep != nullptr) {
          std::memcpy(guid, ep->participant_key.v, sizeof guid);
          dds_builtintopic_free_endpoint(ep);
        } else if (!opt.identities) {
          std::memcpy(guid, &handles[static_cast<std::size_t>(i)], sizeof(dds_instance_handle_t));
        }
        for (std::size_t k = 0; k < kPeers; ++k)
          if (peers[k].used && std::memcmp(peers[k].guid, guid, sizeof guid) == 0) alive[k] = true;
      }
    }
    for (auto& w : writer_refs) {
      if (w.peer < 0) continue;
      dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(w.reader, w.handle);
      if (ep == nullptr) {
        w = WriterRef{};
        continue;
      }
      dds_builtintopic_free_endpoint(ep);
    }
    for (std::size_t i = 0; i < kPeers; ++i) {
      Peer& p = peers[i];
      if (!p.used || alive[i] || p.count > 0 || source_has_pending(p.source)) continue;
      for (auto& w : writer_refs)
        if (w.peer == static_cast<int>(i)) w = WriterRef{};
      validator.forget(p.source);
      p.used = false;
    }
  }

  void handle_command(const gpt_dds_Command& c, int pi, Reason pre) {
    c_cmd_rx.fetch_add(1, std::memory_order_relaxed);
    const auto st = static_cast<core::State>(state.load(std::memory_order_acquire));
    const double now_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    Peer* peer = pi >= 0 ? &peers[static_cast<std::size_t>(pi)] : nullptr;
    Reason r = pre;
    if (r == Reason::kNone && peer != nullptr && !peer->may_command) r = Reason::kNotAuthorized;
    // A command behind this participant's unanswered ones is judged by the
    // core after them (the state they lead to is not known yet).
    const bool in_flight = peer != nullptr && source_has_queued(peer->source);
    if (r == Reason::kNone) r = validator.check(c, st, peer != nullptr ? peer->source : 0, now_s, !in_flight);
    char sender[49];
    sanitize_sender(c.sender, sender);
    char detail[96] = "";
    int n = 0;
    if (r == Reason::kNotAllowedInState || r == Reason::kMotorErrorLatched)
      n = std::snprintf(detail, sizeof detail, "(%s)", state_name(static_cast<std::uint8_t>(st)));
    // Under DDS Security the authenticated identity is named in the text.
    if (opt.identities && peer != nullptr && n >= 0 && static_cast<std::size_t>(n) < sizeof detail)
      std::snprintf(detail + n, sizeof detail - static_cast<std::size_t>(n), "%s[from %s]", n > 0 ? " " : "",
                    peer->name);

    if (r == Reason::kNone && c.kind == static_cast<std::uint8_t>(core::CommandKind::kSetParam) &&
        c.param == kParamTelemetryRate_Hz) {
      rate_Hz.store(c.value, std::memory_order_relaxed);
      char d[160];
      std::snprintf(d, sizeof d, "telemetry_rate_Hz = %g%s%s", c.value, detail[0] ? " " : "", detail);
      ack_event(true, sender, c.seq, c.kind, 0, last_t_s.load(std::memory_order_relaxed), d);
      publish_status();
      return;
    }
    if (r == Reason::kNone) {
      const std::uint64_t source = peer != nullptr ? peer->source : 0;
      core::OperatorCommand oc = to_core(c, opt.params.profile);
      internal_counter = (internal_counter + 1) & kInternalSeqMask;
      if (internal_counter == 0) internal_counter = 1;
      oc.seq = kInternalSeqTag | internal_counter;
      // Stop and ManualReelStop take their own lane, unless this participant
      // still has commands queued in the ordinary ring: a console's commands
      // reach the core in the order it sent them (a Start then a Stop must
      // not become a Stop then a Start). The ordinary ring keeps its last
      // kStopHeadroom slots for them, so a Stop is never refused as busy.
      const bool is_stop = stop_kind(c.kind);
      const bool lane = is_stop && stop_out != nullptr && !source_has_queued(source);
      runtime::CommandRing& ring = lane ? *stop_out : cmd_out;
      const bool room = is_stop || cmd_out.size() + kStopHeadroom < cmd_out.capacity();
      add_pending(oc.seq, c, source, lane, opt.identities && peer != nullptr ? peer->name : "");  // before the push: the core may answer at once
      if (room && ring.try_push(oc)) {
        c_cmd_posted.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      drop_pending(oc.seq);
      r = Reason::kBusy;
    }
    c_rej_bridge.fetch_add(1, std::memory_order_relaxed);
    ack_event(false, sender, c.seq, c.kind, static_cast<std::uint8_t>(r), last_t_s.load(std::memory_order_relaxed), detail);
    // The status carries the rejection count: at most 10 Hz from here, so
    // a flood of rejected commands does not become a flood of status
    // samples that slows this thread down; the last one follows the burst.
    const auto now = std::chrono::steady_clock::now();
    if (now - last_reject_status >= std::chrono::milliseconds(100)) {
      last_reject_status = now;
      reject_status_due = false;
      publish_status();
    } else {
      reject_status_due = true;
    }
  }

  /// Every Stop / ManualReelStop waiting on gpt_stop, at once.
  bool drain_stop() {
    gpt_dds_Command buf[kTakeBatch];
    void* ptrs[kTakeBatch];
    dds_sample_info_t info[kTakeBatch];
    for (int i = 0; i < kTakeBatch; ++i) ptrs[i] = &buf[i];
    bool any = false;
    for (;;) {
      const dds_return_t n = dds_take(stop_reader, ptrs, info, kTakeBatch, kTakeBatch);
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        if (!info[i].valid_data) continue;
        any = true;
        c_stops.fetch_add(1, std::memory_order_relaxed);
        Reason why = Reason::kNone;
        const int pi = resolve(info[i].publication_handle, stop_reader, why);
        // gpt_stop carries Stop and ManualReelStop only.
        if (why == Reason::kNone && !stop_kind(buf[i].kind)) why = Reason::kUnknownCommand;
        // This participant's own earlier commands go first (a Start then a
        // Stop stays a Start then a Stop); nobody else's are in front.
        if (pi >= 0) {
          (void)intake();
          Peer& p = peers[static_cast<std::size_t>(pi)];
          while (p.count > 0) serve_one(pi);
        }
        handle_command(buf[i], pi, why);
      }
    }
    return any;
  }

  /// Take what gpt_commands holds into the senders' queues (a full queue:
  /// that sender's command is answered busy at once).
  bool intake() {
    gpt_dds_Command buf[kTakeBatch];
    void* ptrs[kTakeBatch];
    dds_sample_info_t info[kTakeBatch];
    for (int i = 0; i < kTakeBatch; ++i) ptrs[i] = &buf[i];
    const dds_return_t n = dds_take(cmd_reader, ptrs, info, kTakeBatch, kTakeBatch);
    if (n <= 0) return false;
    for (dds_return_t i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      Reason why = Reason::kNone;
      const int pi = resolve(info[i].publication_handle, cmd_reader, why);
      if (pi < 0) {
        handle_command(buf[i], pi, why);
        continue;
      }
      Peer& p = peers[static_cast<std::size_t>(pi)];
      if (p.count == kPeerQueue) {
        handle_command(buf[i], pi, Reason::kBusy);
        continue;
      }
      p.q[(p.head + p.count) % kPeerQueue] = buf[i];
      ++p.count;
    }
    return true;
  }

  void serve_one(int pi) {
    Peer& p = peers[static_cast<std::size_t>(pi)];
    const gpt_dds_Command c = p.q[p.head];
    p.head = (p.head + 1) % kPeerQueue;
    --p.count;
    handle_command(c, pi, Reason::kNone);
  }

  /// One queued command of every peer in turn, gpt_stop drained between them.
  bool serve_round() {
    bool any = false;
    for (std::size_t k = 0; k < kPeers; ++k) {
      const std::size_t i = (rr + k) % kPeers;
      Peer& p = peers[i];
      if (!p.used || p.count == 0) continue;
      serve_one(static_cast<int>(i));
      any = true;
      (void)drain_stop();
    }
    rr = (rr + 1) % kPeers;
    return any;
  }

  void command_loop() {
    while (!stop_req.load(std::memory_order_acquire)) {
      (void)dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(200));
      for (;;) {
        bool work = drain_stop();
        work = intake() || work;
        work = serve_round() || work;
        if (!work || stop_req.load(std::memory_order_acquire)) break;
      }
      sweep();
      if (reject_status_due) {
        reject_status_due = false;
        last_reject_status = std::chrono::steady_clock::now();
        publish_status();
      }
    }
  }
};

Bridge::Bridge(const BridgeOptions& opt, runtime::TelemetryRing& telemetry_in, runtime::CommandRing& commands_out,
               runtime::CommandRing* stop_out)
    : impl_(std::make_unique<Impl>(opt, telemetry_in, commands_out, stop_out)) {
  Impl& m = *impl_;
  if (!(opt.params.control_rate_Hz > 0.0) || !(opt.telemetry_rate_Hz >= 1.0) || opt.telemetry_rate_Hz > opt.params.control_rate_Hz)
    throw std::runtime_error("dds bridge: telemetry_rate_Hz must be within [1, control_rate_Hz]");
  if (opt.domain_id > 230) throw std::runtime_error("dds bridge: domain id must be 0..230");
  if (m.opt.daemon_id.empty()) m.opt.daemon_id = random_id();
  m.rate_Hz.store(opt.telemetry_rate_Hz);

  if (!opt.dds_config.empty())
    m.domain = Entity(check(dds_create_domain(opt.domain_id, opt.dds_config.c_str()),
                            "dds_create_domain (DDS configuration or security files)"));
  m.participant = Entity(check(dds_create_participant(opt.domain_id, nullptr, nullptr), "dds_create_participant"));
  const dds_entity_t pp = m.participant;
  const dds_entity_t t_tel = create_topic(pp, TopicId::kTelemetry);
  const dds_entity_t t_ev = create_topic(pp, TopicId::kEvents);
  const dds_entity_t t_cmd = create_topic(pp, TopicId::kCommands);
  const dds_entity_t t_stop = create_topic(pp, TopicId::kStop);
  const dds_entity_t t_st = create_topic(pp, TopicId::kStatus);
  m.tel_writer = create_writer(pp, t_tel, TopicId::kTelemetry);
  m.ev_writer = create_writer(pp, t_ev, TopicId::kEvents);
  m.st_writer = create_writer(pp, t_st, TopicId::kStatus);
  m.cmd_reader = create_reader(pp, t_cmd, TopicId::kCommands);
  m.stop_reader = create_reader(pp, t_stop, TopicId::kStop);
  m.waitset = check(dds_create_waitset(pp), "dds_create_waitset");
  m.guard = check(dds_create_guardcondition(pp), "dds_create_guardcondition");
  m.readcond = check(dds_create_readcondition(m.cmd_reader, DDS_ANY_STATE), "dds_create_readcondition");
  m.stopcond = check(dds_create_readcondition(m.stop_reader, DDS_ANY_STATE), "dds_create_readcondition");
  check(dds_waitset_attach(m.waitset, m.readcond, 0), "dds_waitset_attach");
  check(dds_waitset_attach(m.waitset, m.stopcond, 2), "dds_waitset_attach");
  check(dds_waitset_attach(m.waitset, m.guard, 1), "dds_waitset_attach");

  gpt_dds_Status& st = m.status;
  set_string(st.daemon_id, m.opt.daemon_id);
  set_string(st.software_version, opt.software_version);
  set_string(st.dds_version, std::string("Cyclone DDS ") + DDS_VERSION);
  set_string(st.device_profile, opt.params.profile == core::DeviceProfile::kGpt ? "gpt" : "force_display");
  set_string(st.backend, opt.backend);
  set_string(st.config_digest, opt.config_digest);
  set_string(st.rt_status, opt.rt_status);
  st.degraded = opt.degraded;
  st.state = static_cast<std::uint8_t>(core::State::kIdle);
  st.running = true;
  st.control_rate_Hz = opt.params.control_rate_Hz;
  st.max_force_N = opt.params.supervisor.max_force_N;
  st.min_force_N = core::min_controllable_force_N(opt.params.brake, opt.params.spool.radius_m);
  m.publish_status();
}

Bridge::~Bridge() {
  stop();
  impl_->participant.reset();
  impl_->domain.reset();
}

void Bridge::start() {
  Impl& m = *impl_;
  if (m.started) return;
  m.started = true;
  m.pub_thread = std::thread([&m] { m.publisher_loop(); });
  m.cmd_thread = std::thread([&m] { m.command_loop(); });
}

void Bridge::stop() {
  Impl& m = *impl_;
  if (m.stopped) return;
  m.stopped = true;
  m.stop_req.store(true, std::memory_order_release);
  (void)dds_set_guardcondition(m.guard, true);
  if (m.pub_thread.joinable()) m.pub_thread.join();
  if (m.cmd_thread.joinable()) m.cmd_thread.join();
  std::lock_guard<std::mutex> lk(m.st_mu);
  m.status.running = false;
  m.write_status_locked();
}

// A trial event (started or saved) names the file; the status remembers it.
void Bridge::trial_event(std::uint8_t kind, std::uint32_t trial, const std::string& file, double t_s) {
  Impl& m = *impl_;
  gpt_dds_Event ev{};
  ev.t_s = t_s;
  ev.kind = kind;
  ev.trial = trial;
  set_string(ev.text, file);
  m.write_event(ev);
  std::lock_guard<std::mutex> lk(m.st_mu);
  set_string(m.status.last_trial_file, file);
  m.write_status_locked();
}

void Bridge::trial_started(std::uint32_t trial, const std::string& file, double t_s) {
  {
    std::lock_guard<std::mutex> lk(impl_->st_mu);
    set_string(impl_->status.recording_error, "");
  }
  trial_event(static_cast<std::uint8_t>(EventKind::kTrialStarted), trial, file, t_s);
}

void Bridge::trial_failed(std::uint32_t trial, const std::string& reason, double t_s) {
  Impl& m = *impl_;
  gpt_dds_Event ev{};
  ev.t_s = t_s;
  ev.kind = static_cast<std::uint8_t>(EventKind::kRecordingFailed);
  ev.trial = trial;
  set_string(ev.text, reason);
  m.write_event(ev);
  std::lock_guard<std::mutex> lk(m.st_mu);
  set_string(m.status.recording_error, reason.empty() ? std::string("recording failed") : reason);
  m.write_status_locked();
}

void Bridge::trial_saved(std::uint32_t trial, const std::string& file, double t_s) {
  trial_event(static_cast<std::uint8_t>(EventKind::kTrialSaved), trial, file, t_s);
}

void Bridge::set_rt_status(const std::string& text, bool degraded) {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> lk(m.st_mu);
  m.opt.degraded = degraded;
  set_string(m.status.rt_status, text);
  m.status.degraded = degraded || m.status.degraded;
  m.write_status_locked();
}

const std::string& Bridge::daemon_id() const noexcept { return impl_->opt.daemon_id; }
double Bridge::telemetry_rate_Hz() const noexcept { return impl_->rate_Hz.load(); }

Bridge::Counters Bridge::counters() const noexcept {
  const Impl& m = *impl_;
  Counters c;
  c.telemetry_in = m.c_tel_in.load();
  c.telemetry_published = m.c_tel_pub.load();
  c.events_published = m.c_ev_pub.load();
  c.commands_received = m.c_cmd_rx.load();
  c.commands_posted = m.c_cmd_posted.load();
  c.rejected_by_bridge = m.c_rej_bridge.load();
  c.acks_from_core = m.c_acks.load();
  c.write_errors = m.c_write_err.load();
  c.stops_received = m.c_stops.load();
  return c;
}

}  // namespace gpt::dds
