// The one-way latency of a cache line between two CPUs: two threads, pinned to CPUs a and b,
// bounce one atomic counter. The threads of a step share their halo rows' cache lines at every
// synchronisation, so this latency bounds how well a small case gains from threads on a given
// machine (docs/performance.md Threads); scripts/bench --pair reports it beside the speed-ups.
// Usage: core_latency [A B]   (default CPUs 0 and 1; prints the median of 7 rounds, in ns)
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

namespace {

bool pin_to(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

/// One round of `trips` round trips between CPUs a and b: the one-way time per transfer (s).
double one_way(int a, int b, int trips) {
  alignas(64) std::atomic<long> turn{0};
  bool pinned_b = false;  // written by the partner, read after it is joined
  std::thread partner([&] {
    pinned_b = pin_to(b);
    for (long k = 0; k < trips; ++k) {
      while (turn.load(std::memory_order_acquire) != 2 * k + 1) {
      }
      turn.store(2 * k + 2, std::memory_order_release);
    }
  });
  const bool pinned_a = pin_to(a);
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < trips; ++k) {
    turn.store(2 * k + 1, std::memory_order_release);
    while (turn.load(std::memory_order_acquire) != 2 * k + 2) {
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  partner.join();
  if (!pinned_a || !pinned_b) {
    std::fprintf(stderr, "core_latency: cannot pin to CPUs %d and %d\n", a, b);
    std::exit(2);
  }
  return std::chrono::duration<double>(t1 - t0).count() / (2.0 * trips);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 1 && argc != 3) {
    std::fprintf(stderr, "usage: core_latency [CPU_A CPU_B]\n");
    return 2;
  }
  const int a = argc == 3 ? std::atoi(argv[1]) : 0, b = argc == 3 ? std::atoi(argv[2]) : 1;
  if (a == b || a < 0 || b < 0 || a >= CPU_SETSIZE || b >= CPU_SETSIZE) {
    std::fprintf(stderr, "core_latency: CPUs %d and %d: two different CPUs allowed\n", a, b);
    return 2;
  }
  std::vector<double> rounds;
  for (int r = 0; r < 7; ++r) rounds.push_back(one_way(a, b, 200000));
  std::sort(rounds.begin(), rounds.end());
  std::printf(
      "core_latency_ns %.1f (one way, CPUs %d and %d, median of 7 rounds of 2e5 round "
      "trips; fastest %.1f, slowest %.1f)\n",
      rounds[3] * 1e9, a, b, rounds.front() * 1e9, rounds.back() * 1e9);
  return 0;
}
