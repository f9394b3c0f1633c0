// The time one cache line takes from one core to another: two OpenMP
// threads hand a counter back and forth; prints the one-way time in ns
// (half a round trip, median of 5 rounds of 100 000). On a VM it shows where
// the host placed the vCPUs (same core complex: tens of ns; apart: hundreds),
// which decides what threads sharing data gain (docs/performance.md).
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <vector>

int main() {
  alignas(64) static std::atomic<long> token{0};
  constexpr long kTrips = 100000;
  std::vector<double> one_way;
  bool two = true;
  for (int round = 0; round < 5; ++round) {
    token.store(0);
    const double t0 = omp_get_wtime();
#pragma omp parallel num_threads(2)
    {
      const long me = omp_get_thread_num();
#pragma omp single
      two = omp_get_num_threads() == 2;
      if (two)
        for (long i = 0; i < kTrips; ++i) {
          while (token.load(std::memory_order_acquire) != 2 * i + me) {
          }
          token.store(2 * i + me + 1, std::memory_order_release);
        }
    }
    one_way.push_back((omp_get_wtime() - t0) / kTrips / 2 * 1e9);
  }
  if (!two) {
    std::fprintf(stderr, "lsc_core_latency: needs two threads (OMP_THREAD_LIMIT?)\n");
    return 1;
  }
  std::sort(one_way.begin(), one_way.end());
  std::printf("%.0f\n", one_way[2]);
}
