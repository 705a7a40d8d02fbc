// The closed loop's hot path makes no heap allocation: every sample (measure,
// reference, controller, plant command, metrics, recording, integration) runs
// on storage sized at construction. Counted by interposing malloc and its
// relatives for this test executable (glibc: the __libc_* entry points); the
// counter is thread-local and counts only while a test asks it to. Under
// AddressSanitizer (the asan preset) the sanitizer owns malloc, so nothing is
// interposed and the tests are skipped.
#include <cstddef>
#include <cstdlib>
#include <vector>

#include <gtest/gtest.h>

#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/closed_loop_stepper.h"
#include "sera/tuning/lane_flights.h"

#if defined(__SANITIZE_ADDRESS__)
#define SERA_CAN_COUNT_ALLOCATIONS 0
#else
#define SERA_CAN_COUNT_ALLOCATIONS 1
#endif

#if SERA_CAN_COUNT_ALLOCATIONS
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* pointer);
}
#endif

namespace {
thread_local bool counting = false;
thread_local long allocations = 0;
void Count() {
  if (counting) ++allocations;
}
}  // namespace

#if SERA_CAN_COUNT_ALLOCATIONS
extern "C" {
void* malloc(std::size_t size) noexcept {
  Count();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  Count();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  Count();
  return __libc_realloc(pointer, size);
}
void free(void* pointer) noexcept { __libc_free(pointer); }
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  Count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  Count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  Count();
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;  // ENOMEM
}
}
#endif  // SERA_CAN_COUNT_ALLOCATIONS

namespace sera::tuning {
namespace {

class AllocationCounter {
 public:
  AllocationCounter() {
    allocations = 0;
    counting = true;
  }
  ~AllocationCounter() { counting = false; }
  long count() const { return allocations; }
};

TEST(AllocationCounter, SeesVectorsAndEigen) {
  if (!SERA_CAN_COUNT_ALLOCATIONS) GTEST_SKIP() << "AddressSanitizer owns malloc: nothing is interposed";
  long seen = 0;
  {
    AllocationCounter counter;
    std::vector<double> v(100, 1.0);
    Eigen::VectorXd e = Eigen::VectorXd::Ones(100);
    seen = counter.count() + static_cast<long>(v[0] + e[0]) * 0;
  }
  EXPECT_GE(seen, 2);
}

long AllocationsPerFlightSegment(IntegratorKind integrator, bool record) {
  const auto params = models::AerialManipulatorParameters::Seed();
  SimulationOptions options;
  options.integrator = integrator;
  Scenario s = Scenario::Seed(3);
  s.duration_s = 6.0;
  const ClosedLoopSimulator sim(params, {}, s, options);
  CascadedPidController pid(PidGains::Named("set6", 3), params, {});
  ClosedLoopStepper loop(sim, pid, record);
  for (int k = 0; k < 3; ++k) loop.Step();  // first samples size the integrator's storage
  AllocationCounter counter;
  for (int k = 0; k < 200; ++k) EXPECT_EQ(loop.Step(), StepStatus::kRunning);
  return counter.count();
}

TEST(ClosedLoopStepper, StepsWithoutHeapAllocation) {
  if (!SERA_CAN_COUNT_ALLOCATIONS) GTEST_SKIP() << "AddressSanitizer owns malloc: nothing is interposed";
  for (IntegratorKind kind : {IntegratorKind::kRk4, IntegratorKind::kDp54, IntegratorKind::kBs32}) {
    EXPECT_EQ(AllocationsPerFlightSegment(kind, false), 0) << ToString(kind) << ", metrics only";
    EXPECT_EQ(AllocationsPerFlightSegment(kind, true), 0) << ToString(kind) << ", trajectory recorded";
  }
}

// Flights in lanes allocate per flight (its controller, stepper and result),
// never per sample: 8 flights of 2 s and of 8 s in 3 lanes make about the
// same number of allocations, although the longer ones fly 300 more samples
// each (2,400 in all). A flight's result allocates a little differently with
// its outcome (e.g. whether a joint has settled), hence "about".
long AllocationsOfLaneFlights(double duration_s) {
  const auto params = models::AerialManipulatorParameters::Seed();
  Scenario s = Scenario::Seed(3);
  s.duration_s = duration_s;
  const ClosedLoopSimulator sim(params, {}, s, {});
  const std::vector<std::string> sets = {"set4", "set5", "set6"};
  std::vector<PidGains> gains;
  for (const auto& name : sets) gains.push_back(PidGains::Named(name, 3));
  LaneFlights flier(sim, 3, false);
  AllocationCounter counter;
  const auto results = flier.Fly(8, [&](int i) {
    return std::make_unique<CascadedPidController>(gains[i % 3], params, CascadedPidOptions{});
  });
  const long count = counter.count();
  for (const auto& r : results) EXPECT_EQ(r.status, SimulationStatus::kCompleted);
  return count;
}

TEST(LaneFlights, AllocatePerFlightNotPerSample) {
  if (!SERA_CAN_COUNT_ALLOCATIONS) GTEST_SKIP() << "AddressSanitizer owns malloc: nothing is interposed";
  const long short_flights = AllocationsOfLaneFlights(2.0), long_flights = AllocationsOfLaneFlights(8.0);
  EXPECT_GT(short_flights, 0);
  EXPECT_LE(std::abs(long_flights - short_flights), 8 * 2) << short_flights << " against " << long_flights;
}

}  // namespace
}  // namespace sera::tuning
