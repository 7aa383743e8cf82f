// VirtualPlant::read()/write() (the control-thread path: walker, CVODE steps
// and re-inits, sensor models) never allocate. Counts C allocations (CVODE is
// C: malloc/calloc/realloc, interposed via glibc's __libc_* entry points) and
// C++ operator new in this test binary only.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>

#include "gpt/plant/virtual_plant.hpp"

// AddressSanitizer replaces malloc itself: interposing it too crashes the
// binary at start-up. The sanitizer build runs the same loop (so ASan checks
// the path) but cannot count; the default build counts.
#if defined(__SANITIZE_ADDRESS__)
#define GPT_COUNT_ALLOCS 0
#else
#define GPT_COUNT_ALLOCS 1
#endif

#if GPT_COUNT_ALLOCS
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
}

namespace {
std::atomic<long> g_allocs{0};
bool g_trap = false;
}

extern "C" void* malloc(std::size_t n) {
  if (g_trap) __builtin_trap();
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t a, std::size_t b) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
extern "C" void free(void* p) { __libc_free(p); }

void* operator new(std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
#else
namespace {
std::atomic<long> g_allocs{0};
bool g_trap = false;
}  // namespace
#endif

TEST(VirtualPlantNoAlloc, ReadWriteDoNotAllocate) {
  using namespace gpt::plant;
  Scenario s = load_scenario(std::string(GPT_SOURCE_DIR) + "/config/scenarios/verification-60bl.yaml");
  FaultEvent snap;
  snap.t_s = 9.0;
  snap.kind = FaultKind::kCableSnap;
  s.faults = {snap};
  VirtualPlant be(s, 1e-3);
  be.configure();
  be.activate();
  gpt::SensorFrame f;
  gpt::GroundTruth g;
  be.cue(gpt::OperatorCue::kStart, 0.0);
  long during = -1;
  long before = g_allocs.load();
  for (long k = 1; k <= 10000; ++k) {
    if (k == 2) {  // the very first CVode call sets up the solver (allocates once)
      before = g_allocs.load();
      g_trap = std::getenv("GPT_TRAP_ALLOC") != nullptr;
    }
    const double t = static_cast<double>(k) * 1e-3;
    be.read(t, f);
    be.truth(g);
    // Brake steps on resisted single stance (re-inits, overshoot), motor at 0.75 A.
    const bool resist = g.r_contact && !g.ur_contact;
    be.write(gpt::ActuatorCommand{resist ? 0.1445 : 0.0, 0.75});
  }
  g_trap = false;
  during = g_allocs.load() - before;
#if GPT_COUNT_ALLOCS
  EXPECT_EQ(during, 0);
#else
  (void)during;
  std::printf("note: allocation counting is off under AddressSanitizer (it owns malloc); "
              "the default build asserts zero allocations\n");
#endif
  EXPECT_GT(be.stats().reinits, 10u) << "the loop exercised re-initialisation";
  EXPECT_GT(be.state()[kPos], 5.0) << "the person walked";
}
