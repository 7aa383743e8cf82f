// gpt-plant — the virtual plant in real time as its own process, speaking
// the rig's real wire protocols on pseudo-terminals (DESIGN §4; docs/hil.md).
//
//   gpt-plant --scenario FILE --link-dir DIR [--truth FILE] [--duration S]
//             [--resisted-side left|right] [--api-mode 1|2] [--actuators mcu|can]
//             [--wait-for-host S] [--encoder-offset N] [--daemon-t0-file FILE] [--quiet]
//
// Links (symlinks to ptys): DIR/xbee (the wearable's radio, XBee API
// frames), DIR/mcu (the microcontroller protocol: encoder, sonar, load
// cell, set-points), DIR/can (with --actuators can: an slcan adapter with a
// CiA 402 torque drive that drives the motor; the brake stays on DIR/mcu).
// Clock: the scenario's times (operator script, faults, wire faults) are
// the daemon's. With --daemon-t0-file (tools/hil writes the daemon's loop
// origin there, CLOCK_MONOTONIC seconds, as soon as gptd logs it) plant time
// is CLOCK_MONOTONIC − that origin, i.e. the daemon's t_s; gpt-plant waits
// for the file after the handshake, the plant standing still meanwhile.
// Without it, plant time 0 is the moment the host completes the mcu
// handshake (gptd does that while starting its devices, a little before its
// loop starts). One loop at the control period (1 ms):
// host bytes → set-points of the actuator link applied to the plant
// (zero-order hold) → the scenario's operator script cues the simulated
// person (the side channel: the person hears the operator; the daemon
// runs the same script) → plant.read → radio frames as the plant's radio
// model delivers them, mcu reports at its rate → the truth row.
// Wire faults from the scenario: serial_unplug closes the mcu line,
// radio_unplug the xbee line and can_unplug (--actuators can only) the
// slcan line for their window (replugged after; the drive behind the
// adapter keeps running and takes its torque away at its RPDO deadline);
// wire_corrupt corrupts each byte sent with probability `value`.
// Truth: one CSV row per loop (docs/hil.md), stamped with CLOCK_MONOTONIC
// so tools/hil can join it to the daemon's recording by time.
// Exit: at --duration (default: the scenario's end_time_s + 1 s) or on
// SIGINT/SIGTERM; the links are removed. Exit codes: 0 done, 2 usage,
// 3 bad scenario (also: can_unplug without --actuators can), 4 a link could
// not be made, 5 the host never connected.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "gpt/emulator/can_link.hpp"
#include "gpt/emulator/links.hpp"
#include "gpt/plant/scenario.hpp"
#include "gpt/plant/sensors.hpp"
#include "gpt/plant/virtual_plant.hpp"
#include "gpt/rt/rt.hpp"
#include "gpt/yamlcheck/reader.hpp"

namespace {

volatile sig_atomic_t g_stop = 0;
extern "C" void on_signal(int) { g_stop = 1; }

double mono_s() { return 1e-9 * static_cast<double>(gpt::rt::monotonic_ns()); }

bool cue_of(gpt::plant::ScriptKind k, gpt::OperatorCue& c) {
  using gpt::plant::ScriptKind;
  switch (k) {
    case ScriptKind::kStart: c = gpt::OperatorCue::kStart; return true;
    case ScriptKind::kStop: c = gpt::OperatorCue::kStop; return true;
    case ScriptKind::kReel: c = gpt::OperatorCue::kReel; return true;
    case ScriptKind::kManualReelStart: c = gpt::OperatorCue::kManualReelStart; return true;
    case ScriptKind::kManualReelStop: c = gpt::OperatorCue::kManualReelStop; return true;
    case ScriptKind::kSet: return false;
  }
  return false;
}

const char* kTruthHeader =
    "mono_s,plant_t_s,true_r_contact,true_ur_contact,true_tension_N,true_pelvis_x_m,true_pelvis_v_m_s,"
    "true_grf_r_N,true_grf_ur_N,true_brake_torque_Nm,true_motor_torque_Nm,brake_applied_A,motor_applied_A,"
    "wearable_switches,mcu_plugged,xbee_plugged,can_plugged";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gpt-plant: the virtual plant in real time behind the rig's wire protocols on pseudo-terminals"};
  std::string scenario_file, link_dir, truth_file, side = "left", actuators = "mcu";
  double duration_s = -1.0, wait_host_s = 30.0;
  int api_mode = 2;
  int rt_priority = 60;  // below the daemon's control (80) and I/O (70) threads on a shared machine
  long long encoder_offset = 0xFFFFF000LL;  // the 32-bit counter wraps ~1 rev after the start
  bool quiet = false;
  std::string t0_file;
  app.add_option("--scenario", scenario_file, "scenario (YAML): rig, subject, walk, sensors, faults, operator script")
      ->required();
  app.add_option("--link-dir", link_dir,
                 "directory for the link symlinks xbee and mcu, and can with --actuators can (created if missing)")
      ->required();
  app.add_option("--truth", truth_file, "truth CSV (default: LINK-DIR/truth.csv)");
  app.add_option("--duration", duration_s, "seconds of plant time to run (default: scenario end_time_s + 1)")
      ->check(CLI::Range(0.001, 1e6));
  app.add_option("--resisted-side", side, "which shoe is resisted (wearable payload: bits 0-5 left)")
      ->check(CLI::IsMember({"left", "right"}));
  app.add_option("--api-mode", api_mode, "the radio's XBee API mode (AP): 1 or 2")->check(CLI::Range(1, 2));
  app.add_option("--actuators", actuators,
                 "mcu: brake and motor set-points from the microcontroller link; can: the motor from a CiA 402 "
                 "drive on LINK-DIR/can (slcan), the brake from the microcontroller")
      ->check(CLI::IsMember({"mcu", "can"}));
  app.add_option("--wait-for-host", wait_host_s, "seconds to wait for the host's handshake on the mcu link")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--encoder-offset", encoder_offset, "added to the microcontroller's 32-bit encoder counter");
  app.add_option("--daemon-t0-file", t0_file,
                 "file that will hold the daemon's loop t0 (CLOCK_MONOTONIC s): plant time = daemon time");
  app.add_option("--rt-priority", rt_priority,
                 "SCHED_FIFO priority of the plant's loop, the rig's own hardware, so that the host's load "
                 "cannot stall it (0 = SCHED_OTHER; refused without CAP_SYS_NICE, then it runs on and says so)")
      ->check(CLI::Range(0, 99));
  app.add_flag("--quiet", quiet, "no progress lines");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  gpt::plant::Scenario sc;
  try {
    sc = gpt::plant::load_scenario(scenario_file);
  } catch (const gpt::yamlcheck::LoadError& e) {
    std::fprintf(stderr, "gpt-plant: scenario:\n%s", e.errors().str().c_str());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpt-plant: %s: %s\n", scenario_file.c_str(), e.what());
    return 3;
  }
  if (duration_s < 0.0) duration_s = sc.end_time_s + 1.0;
  if (actuators != "can") {
    for (const gpt::plant::FaultEvent& e : sc.faults)
      if (e.kind == gpt::plant::FaultKind::kCanUnplug) {
        std::fprintf(stderr, "gpt-plant: %s: fault can_unplug at t_s %g: there is no CAN link without --actuators can\n",
                     scenario_file.c_str(), e.t_s);
        return 3;
      }
  }

  std::error_code ec;
  std::filesystem::create_directories(link_dir, ec);
  if (ec) {
    std::fprintf(stderr, "gpt-plant: --link-dir %s: %s\n", link_dir.c_str(), ec.message().c_str());
    return 4;
  }
  if (truth_file.empty()) truth_file = (std::filesystem::path(link_dir) / "truth.csv").string();

  const double period_s = 1e-3;
  std::unique_ptr<gpt::plant::VirtualPlant> plant;
  try {
    plant = std::make_unique<gpt::plant::VirtualPlant>(sc, period_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpt-plant: plant: %s\n", e.what());
    return 3;
  }
  if (plant->configure() != gpt::BackendStatus::kOk || plant->activate() != gpt::BackendStatus::kOk) {
    std::fprintf(stderr, "gpt-plant: the plant failed to start\n");
    return 3;
  }

  const auto dir = std::filesystem::path(link_dir);
  gpt::emulator::XbeeLink xbee((dir / "xbee").string(),
                               api_mode == 1 ? gpt::xbee::ApiMode::kUnescaped : gpt::xbee::ApiMode::kEscaped,
                               side == "left", sc.seed * 7919 + 1);
  const std::uint8_t caps = gpt::mcu::kCapEncoder | gpt::mcu::kCapSonar | gpt::mcu::kCapLoadCell |
                            gpt::mcu::kCapBrake | gpt::mcu::kCapMotor;
  const double report_Hz = std::min(std::max(sc.sensors.encoder_rate_Hz, 50.0), 1000.0);
  gpt::emulator::McuLink mcu((dir / "mcu").string(), caps, report_Hz, encoder_offset, sc.seed * 7919 + 2);
  gpt::emulator::ActuatorLink& act = mcu;
  // --actuators can: the motor's current comes from a CiA 402 drive on
  // DIR/can (node 1, 4000 increments/rev, the plant's direction); the brake
  // stays on the microcontroller link.
  std::unique_ptr<gpt::emulator::CanLink> can;
  if (actuators == "can")
    can = std::make_unique<gpt::emulator::CanLink>((dir / "can").string(), gpt::canopen::DriveEmulatorConfig{},
                                                   gpt::canopen::DriveMount{}, sc.rig.encoder_counts_per_rev,
                                                   sc.seed * 7919 + 3);
  for (gpt::emulator::WireLink* l : {static_cast<gpt::emulator::WireLink*>(&xbee), static_cast<gpt::emulator::WireLink*>(&mcu),
                                     static_cast<gpt::emulator::WireLink*>(can.get())}) {
    if (l == nullptr) continue;
    if (!l->open()) {
      std::fprintf(stderr, "gpt-plant: link %s: %s\n", l->path().c_str(), l->error().c_str());
      return 4;
    }
  }
  std::FILE* truth = std::fopen(truth_file.c_str(), "w");
  if (truth == nullptr) {
    std::fprintf(stderr, "gpt-plant: --truth %s: %s\n", truth_file.c_str(), std::strerror(errno));
    xbee.remove();
    mcu.remove();
    if (can) can->remove();
    return 4;
  }
  static char truth_buf[1 << 16];
  std::setvbuf(truth, truth_buf, _IOFBF, sizeof truth_buf);
  std::fprintf(truth, "%s\n", kTruthHeader);

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  std::printf("gpt-plant: scenario '%s' (%s); links %s/xbee %s/mcu%s%s%s; truth %s; waiting for the host\n",
              sc.name.c_str(), sc.source.c_str(), link_dir.c_str(), link_dir.c_str(), can ? " " : "",
              can ? link_dir.c_str() : "", can ? "/can" : "", truth_file.c_str());
  std::fflush(stdout);

  // Until the plant's clock starts the person stands still: the drive's
  // feedback is the plant at t = 0 (the host's drive bring-up and its first
  // SYNC/TPDO cycles happen in this time).
  // The drive keeps its own clock, CLOCK_MONOTONIC since here: its
  // heartbeat and RPDO deadline run in real time while gpt-plant waits for
  // the host and for the daemon's t0 (the host's bring-up and its heartbeat
  // watch run meanwhile), and never step back when plant time starts.
  const double can0_s = mono_s();
  const auto can_now = [can0_s] { return mono_s() - can0_s; };
  gpt::SensorFrame f0{};
  if (can) {
    (void)plant->read(0.0, f0);
    can->report(can_now(), f0);
  }
  // Wait for the host's handshake; the plant's clock starts then.
  const double wait_end = mono_s() + wait_host_s;
  while (!g_stop && !mcu.greeted() && mono_s() < wait_end) {
    mcu.poll(0.0);
    if (can) can->poll(can_now());  // the drive answers the host's bring-up (SDO, NMT) meanwhile
    usleep(1000);
  }
  if (!mcu.greeted()) {
    std::fprintf(stderr, "gpt-plant: no host completed the handshake on %s/mcu within %g s\n", link_dir.c_str(),
                 wait_host_s);
    std::fclose(truth);
    xbee.remove();
    mcu.remove();
    if (can) can->remove();
    return g_stop ? 0 : 5;
  }
  if (rt_priority > 0) {
    gpt::rt::RtRequest req;
    req.priority = rt_priority;
    req.lock_memory = false;
    req.prefault_stack_bytes = 0;
    const gpt::rt::RtResult r = gpt::rt::setup_control_thread_rt(req);
    if (!r.sched_ok)
      std::fprintf(stderr, "gpt-plant: SCHED_FIFO %d refused (%s): the plant runs at SCHED_OTHER\n", rt_priority,
                   std::strerror(r.sched_errno));
  }
  std::int64_t t0_ns = gpt::rt::monotonic_ns();
  if (!t0_file.empty()) {
    // The daemon's loop origin: plant time = daemon time.
    bool have = false;
    const double t0_end = mono_s() + wait_host_s;
    while (!g_stop && !have && mono_s() < t0_end) {
      mcu.poll(0.0);
      if (can) can->poll(can_now());
      if (std::FILE* tf = std::fopen(t0_file.c_str(), "r")) {
        double d0 = 0.0;
        if (std::fscanf(tf, "%lf", &d0) == 1 && d0 > 0.0) {
          t0_ns = static_cast<std::int64_t>(d0 * 1e9);
          have = true;
        }
        std::fclose(tf);
      }
      if (!have) usleep(1000);
    }
    if (!have) {
      std::fprintf(stderr, "gpt-plant: %s: no daemon t0 within %g s\n", t0_file.c_str(), wait_host_s);
      std::fclose(truth);
      xbee.remove();
      mcu.remove();
      if (can) can->remove();
      return g_stop ? 0 : 5;
    }
  }
  std::printf("gpt-plant: host connected; plant t = 0 at CLOCK_MONOTONIC %.6f s\n", 1e-9 * static_cast<double>(t0_ns));
  std::fflush(stdout);

  const gpt::plant::FaultTimeline faults(sc.faults);
  std::size_t next_cue = 0;
  std::uint32_t last_radio = 0;
  long long first_slot = 0, last_seq_n = 0;
  gpt::SensorFrame f{};
  gpt::GroundTruth gt{};
  const auto period_ns = static_cast<std::int64_t>(period_s * 1e9);
  // The first deadline after now (the daemon's t0 may be a little past).
  std::int64_t k = std::max<std::int64_t>(0, (gpt::rt::monotonic_ns() - t0_ns) / period_ns);
  double next_progress = 1.0;
  int rc = 0;
  for (;;) {
    ++k;
    const std::int64_t deadline = t0_ns + k * period_ns;
    gpt::rt::sleep_until_ns(deadline);
    if (g_stop) break;
    const double t = 1e-9 * static_cast<double>(gpt::rt::monotonic_ns() - t0_ns);
    if (t > duration_s) break;

    // Wire faults of the scenario, window by window.
    const bool mcu_out = faults.active(gpt::plant::FaultKind::kSerialUnplug, t) != nullptr;
    const bool radio_out = faults.active(gpt::plant::FaultKind::kRadioUnplug, t) != nullptr;
    if (mcu_out && mcu.plugged()) mcu.unplug();
    if (!mcu_out && !mcu.plugged() && !mcu.replug())
      std::fprintf(stderr, "gpt-plant: replug %s: %s\n", mcu.path().c_str(), mcu.error().c_str());
    if (radio_out && xbee.plugged()) xbee.unplug();
    if (!radio_out && !xbee.plugged() && !xbee.replug())
      std::fprintf(stderr, "gpt-plant: replug %s: %s\n", xbee.path().c_str(), xbee.error().c_str());
    if (can) {
      const bool can_out = faults.active(gpt::plant::FaultKind::kCanUnplug, t) != nullptr;
      if (can_out && can->plugged()) can->unplug();
      if (!can_out && !can->plugged() && !can->replug())
        std::fprintf(stderr, "gpt-plant: replug %s: %s\n", can->path().c_str(), can->error().c_str());
    }
    const gpt::plant::FaultEvent* wc = faults.active(gpt::plant::FaultKind::kWireCorrupt, t);
    const double corrupt = wc != nullptr ? wc->value : 0.0;
    xbee.set_corruption(corrupt);
    mcu.set_corruption(corrupt);
    if (can) can->set_corruption(corrupt);

    mcu.poll(t);
    gpt::ActuatorCommand u = act.outputs(t);
    if (can) {
      can->poll(can_now());
      u.motor_current_A = can->outputs(can_now()).motor_current_A;
    }
    (void)plant->write(u);
    while (next_cue < sc.script.size() && sc.script[next_cue].t_s <= t) {
      gpt::OperatorCue c{};
      if (cue_of(sc.script[next_cue].kind, c)) plant->cue(c, t);
      ++next_cue;
    }
    if (plant->read(t, f) != gpt::BackendStatus::kOk) {
      std::fprintf(stderr, "gpt-plant: the plant's integrator failed at t = %.3f s\n", t);
      rc = 3;
      break;
    }
    if (f.radio_frames != last_radio && f.switches_stamp_s >= 0.0) {
      // The wearable numbers its frames at the radio rate; frames the radio
      // model lost show as gaps. The sending slot is estimated from the
      // arrival less the mean latency; the latency's jitter can put a frame
      // one slot off, so the number never goes back and never repeats
      // (a slot guessed early adds at most one spurious gap for the run).
      const double slot_f = (f.switches_stamp_s - sc.sensors.radio_latency_s) * sc.sensors.radio_rate_Hz;
      long long slot = std::llround(slot_f);
      if (last_radio == 0) first_slot = slot;
      slot -= first_slot;
      const long long seq_n = last_radio == 0 ? 0 : std::max(last_seq_n + 1, slot);
      last_seq_n = seq_n;
      const auto seq = static_cast<std::uint16_t>(seq_n & 0xFFFF);
      last_radio = f.radio_frames;
      xbee.send_switches(f.switches, seq, 90);
    }
    mcu.report(t, f);
    if (can) can->report(can_now(), f);

    plant->truth(gt);
    std::fprintf(truth, "%.6f,%.6f,%d,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%u,%d,%d,%d\n",
                 1e-9 * static_cast<double>(gpt::rt::monotonic_ns()), t, gt.r_contact ? 1 : 0, gt.ur_contact ? 1 : 0,
                 gt.tension_N, gt.pelvis_x_m, gt.pelvis_v_m_s, gt.grf_r_N, gt.grf_ur_N, gt.brake_torque_Nm,
                 gt.motor_torque_Nm, gt.brake_applied_A, gt.motor_applied_A, gt.wearable_switches,
                 mcu.plugged() ? 1 : 0, xbee.plugged() ? 1 : 0, can ? (can->plugged() ? 1 : 0) : 0);
    if (!quiet && t >= next_progress) {
      std::printf("gpt-plant: t %.1f s  radio frames %u  mcu reports %u, set-points %u  brake %.3f A motor %+.3f A\n", t,
                  xbee.frames_sent(), mcu.reports_sent(), mcu.setpoints(), gt.brake_applied_A, gt.motor_applied_A);
      std::fflush(stdout);
      next_progress += 1.0;
    }
  }
  std::fclose(truth);
  xbee.remove();
  mcu.remove();
  if (can) {
    can->remove();
    std::printf("gpt-plant: can: frames from the host %u, adapter errors %u, RPDO deadline expiries %u\n",
                can->frames_from_host(), can->adapter_errors(), can->drive().rpdo_timeouts());
  }
  std::printf("gpt-plant: done: radio frames %u, mcu reports %u, set-points received %u (bad frames from the host %u), "
              "bytes corrupted %llu\n",
              xbee.frames_sent(), mcu.reports_sent(), mcu.setpoints(),
              mcu.rx_counters().bad_cobs + mcu.rx_counters().bad_crc + mcu.rx_counters().bad_type,
              static_cast<unsigned long long>(xbee.bytes_corrupted() + mcu.bytes_corrupted()));
  return rc;
}
