// A fake rig for the loop tests: one device component walking in place and a
// simulation side channel that records the operator cues it is given.
#pragma once

#include <atomic>
#include <memory>
#include <vector>

#include "gpt/backend/device.hpp"
#include "gpt/backend/sim_link.hpp"
#include "gpt/runtime/control_loop.hpp"

#include <thread>

namespace gpt::test {

class FakeDevice final : public Device {
 public:
  const char* name() const noexcept override { return "fake"; }
  std::uint32_t provides() const noexcept override {
    return kProvidesSwitches | kProvidesEncoder | kProvidesBrake | kProvidesMotor;
  }
  ActuatorCommand last{};
  int writes = 0;
  double runaway_from_s = -1.0;         ///< the shaft turns the reel way from then on
  double load_cell_N = -1.0;            ///< >= 0: a load cell reads this tension (every tick)
  std::atomic<bool> fail_reads{false};  ///< unplugged: every read fails
  std::atomic<bool> plugged{true};      ///< configure (recovery) succeeds only when plugged
  std::atomic<int> configures{0};

 protected:
  BackendStatus do_configure() override {
    ++configures;
    return plugged.load() ? BackendStatus::kOk : BackendStatus::kDisconnected;
  }
  BackendStatus do_activate() override { return BackendStatus::kOk; }
  BackendStatus do_deactivate() override { return BackendStatus::kOk; }
  BackendStatus do_read(double now_s, SensorFrame& f) noexcept override {
    if (fail_reads.load()) return BackendStatus::kDisconnected;
    f.t_s = now_s;
    const double stamp = static_cast<double>(static_cast<long>(now_s / 0.01)) * 0.01;
    const bool r_phase = static_cast<long>(now_s / 0.3) % 2 == 0;
    f.switches = r_phase ? kResistedMask : kUnresistedMask;
    f.switches_stamp_s = stamp;
    f.radio_frames = static_cast<std::uint32_t>(now_s / 0.01);
    f.encoder_counts = static_cast<std::int32_t>(now_s * 100.0);  // slow unwinding
    if (runaway_from_s >= 0.0 && now_s > runaway_from_s)  // reel direction at 10 rad/s (4000 counts/rev)
      f.encoder_counts -= static_cast<std::int32_t>((now_s - runaway_from_s) * 10.0 * 4000.0 / 6.283185307179586);
    f.encoder_stamp_s = now_s;
    if (load_cell_N >= 0.0) {
      f.load_cell_N = load_cell_N;
      f.load_cell_stamp_s = now_s;
    }
    return BackendStatus::kOk;
  }
  BackendStatus do_write(const ActuatorCommand& c) noexcept override {
    last = c;
    ++writes;
    return BackendStatus::kOk;
  }
};

/// The simulation side channel: records the cues it is given.
class FakeSim final : public SimLink {
 public:
  struct Ev {
    OperatorCue e;
    double t;
  };
  Ev events[16]{};
  int n_events = 0;
  const FakeDevice* dev = nullptr;
  void cue(OperatorCue e, double t) noexcept override {
    if (n_events < 16) events[n_events++] = {e, t};
  }
  void truth(GroundTruth& g) const noexcept override {
    g = GroundTruth{};
    g.valid = true;
    g.tension_N = dev != nullptr ? dev->last.brake_current_A * 100.0 : 0.0;
  }
};

/// Walks in place: the resisted foot alternates stance with the other foot
/// every 0.3 s; radio frames every 10 ms (100 Hz, §3.3.1); the encoder
/// unwinds slowly while a trial runs so nothing looks like a runaway.
struct FakeRig {
  FakeDevice* dev;
  std::unique_ptr<DeviceSet> set;
  FakeSim sim;
  FakeRig() {
    auto d = std::make_unique<FakeDevice>();
    dev = d.get();
    std::vector<std::unique_ptr<Device>> v;
    v.push_back(std::move(d));
    set = std::make_unique<DeviceSet>(std::move(v));
    sim.dev = dev;
  }
  BackendStatus start() { return set->start(); }
};

/// Runs the loop on this thread while another drains its ring; every sample.
inline std::vector<runtime::TelemetrySample> run_and_drain(runtime::ControlLoop& loop, runtime::TelemetryRing& ring) {
  std::vector<runtime::TelemetrySample> out;
  std::atomic<bool> done{false};
  std::thread consumer([&] {
    runtime::TelemetrySample s;
    for (;;) {
      if (ring.try_pop(s)) {
        out.push_back(s);
      } else if (done.load()) {
        if (ring.empty()) break;
      } else {
        std::this_thread::yield();
      }
    }
  });
  loop.run();
  done = true;
  consumer.join();
  return out;
}

}  // namespace gpt::test
