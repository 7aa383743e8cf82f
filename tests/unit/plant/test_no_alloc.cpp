// Unit test: SensorModel::update()/frame() never allocate (control thread).
// Counts every global operator new in this test binary.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "gpt/plant/sensors.hpp"
#include "synth_gait.hpp"

namespace {
std::atomic<long> g_allocs{0};
}

// Every replaceable form is replaced, so each new pairs with its own delete
// (the sanitizer build checks the pairing).
static void* counted(std::size_t n) noexcept {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new(std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

TEST(SensorModel, UpdateAndFrameDoNotAllocate) {
  namespace gp = gpt::plant;
  gp::SensorParams sp;
  sp.radio_latency_s = 0.5;  // many frames in flight: exercises the ring, and its overflow path
  sp.radio_rate_Hz = 1000.0;
  std::vector<gp::FaultEvent> ev(3);
  ev[0].t_s = 1.0;
  ev[0].duration_s = 0.5;
  ev[0].kind = gp::FaultKind::kRadioBurst;
  ev[1].t_s = 2.0;
  ev[1].kind = gp::FaultKind::kEncoderGlitch;
  ev[1].value = 10;
  ev[2].t_s = 2.5;
  ev[2].duration_s = 0.5;
  ev[2].kind = gp::FaultKind::kSwitchStuckOn;
  ev[2].mask = 0x3;
  gp::SensorModel m(sp, gp::RigParams{}, gp::FaultTimeline(ev), 5);
  const gp::test::SynthGait g;
  gpt::SensorFrame f;
  std::uint32_t frames = 0;
  const long before = g_allocs.load();
  for (long i = 1; i <= 5000; ++i) {
    const gp::TruthSample tr = g.at(static_cast<double>(i) * 0.001);
    m.update(tr);
    m.frame(tr.t_s, f);
    frames = f.radio_frames;
  }
  const long after = g_allocs.load();
  EXPECT_EQ(after - before, 0);
  EXPECT_GT(frames, 1000u);  // the loop did real work
}
