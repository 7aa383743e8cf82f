// Zero-allocation test: the global operator new/delete of this binary count
// calls; after constructing the Controller, ≥ 100 000 steps over varied
// inputs (commands, faults, dropouts, runaways, NaNs) must not allocate.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>

#include "gpt/core/controller.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocs{0};

void* counted_alloc(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
  void* p = std::malloc(n == 0 ? 1 : n);
  if (!p) throw std::bad_alloc();
  return p;
}
void* counted_alloc_aligned(std::size_t n, std::align_val_t al) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(al);
  void* p = std::aligned_alloc(a, ((n + a - 1) / a) * a);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try { return counted_alloc(n); } catch (...) { return nullptr; }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try { return counted_alloc(n); } catch (...) { return nullptr; }
}
void* operator new(std::size_t n, std::align_val_t a) { return counted_alloc_aligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_alloc_aligned(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace gpt::core {
namespace {

long run_steps(const Params& p, int n_steps, bool load_cell = false) {
  Controller c(p);  // the one allocation (pImpl) happens here, before counting
  SensorFrame f;
  std::uint32_t x = 2463534242u;
  auto rnd = [&x] {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return x;
  };
  double theta = 0.0;
  double omega = 0.0;
  const double dt = 0.001;
  std::uint32_t seq = 0;
  g_allocs = 0;
  g_counting = true;
  for (int k = 0; k < n_steps; ++k) {
    const std::uint32_t r = rnd();
    if (k % 5000 == 4999) c.reset();  // leave a latched Motor Error now and then
    if (k % 200 == 0) omega = static_cast<double>(static_cast<int>(r % 9) - 4) * 6.0;  // includes runaways
    theta += omega * dt;
    f.t_s = k * dt;
    if (r % 97 == 0) f.t_s = std::numeric_limits<double>::quiet_NaN();
    if ((r >> 4) % 10 != 0) {  // radio drops 10 %
      f.switches = static_cast<std::uint16_t>((k / 300) % 3 == 0 ? 0x0001 : ((k / 300) % 3 == 1 ? 0x0041 : 0x0040));
      f.switches_stamp_s = k * dt;
      ++f.radio_frames;
    }
    if ((r >> 8) % 50 != 0) {
      f.encoder_counts = static_cast<std::int32_t>(theta * 4000 / 6.283185307179586);
      f.encoder_stamp_s = k * dt;
    }
    f.sonar_m = (r >> 12) % 100 == 0 ? std::numeric_limits<double>::quiet_NaN() : 0.3;
    f.sonar_stamp_s = k * dt;
    if (load_cell && k % 16 == 0) {  // §2.2.2: 62.5 Hz
      f.load_cell_N = (r >> 14) % 60 == 0 ? std::numeric_limits<double>::quiet_NaN() : static_cast<double>((r >> 6) % 90);
      f.load_cell_stamp_s = k * dt;
    }
    OperatorCommand cmd;
    if (k % 37 == 0) {
      cmd.kind = static_cast<CommandKind>(1 + (r >> 16) % 7);
      cmd.seq = ++seq;
      cmd.force_N = (r >> 20) % 11 == 0 ? std::numeric_limits<double>::quiet_NaN() : 56.0;
      cmd.param = static_cast<ParamId>((r >> 24) % (load_cell ? 8 : 7));
      cmd.value = 0.05;
      cmd.haptic = static_cast<HapticKind>((r >> 28) % 4);
      cmd.stiffness_N_m = 500.0;
      cmd.damping_Ns_m = 50.0;
    }
    c.step(f, cmd, dt);
    (void)c.actuator_command();
  }
  g_counting = false;
  return g_allocs.load();
}

TEST(NoAlloc, CounterWorks) {
  g_allocs = 0;
  g_counting = true;
  int* p = new int(3);
  g_counting = false;
  delete p;
  EXPECT_EQ(g_allocs.load(), 1);
}

TEST(NoAlloc, GptStepNeverAllocates) { EXPECT_EQ(run_steps(Params{}, 150000), 0); }

TEST(NoAlloc, CalibrationRunStepNeverAllocates) {
  Params p;
  p.calibration.enabled = true;  // every Start runs the §2.3.1 schedule
  p.calibration.dwell_s = 0.5;
  EXPECT_EQ(run_steps(p, 100000), 0);
}

TEST(NoAlloc, GptStepWithEveryControllerOptionNeverAllocates) {
  Params p;  // the options of config/gpt-plus.yaml (gpt/core/force_loop.hpp)
  p.force_loop.enabled = true;
  p.release_boost.torque_Nm = 0.3;
  p.drag_comp.torque_Nm = 0.105;
  p.brake.compensate_walking_angle = true;
  p.predict.enabled = true;      // predictive gait timing (gpt/core/gait_predictor.hpp)
  EXPECT_EQ(run_steps(p, 150000, true), 0);
}

TEST(NoAlloc, ForceDisplayStepNeverAllocates) { EXPECT_EQ(run_steps(force_display_defaults(), 100000), 0); }

}  // namespace
}  // namespace gpt::core
