// bench_flops: the machine's floating-point throughput on 1 and 2 threads, by
// a loop of independent fused multiply-adds on 4-wide double vectors that
// touches no memory (issue #19: whether the two hardware threads the
// solver gets can double compute-bound work such as the materials phase,
// beside bench_stream's memory bandwidth). A benchmark: it prints its
// figures, asserts nothing.
//
//   bench_flops [seconds per round = 0.5] [rounds = 5]
// Rounds alternate 1 and 2 threads; each thread runs the same number of
// multiply-adds, so a machine whose two threads share one core's vector
// units shows a ratio near 1, two cores near 2.
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "frag/cli.h"

namespace {

typedef double v4 __attribute__((vector_size(32)));

// n passes of 8 independent chains x <- x m + c (8 x 4 lanes x 2 flops per pass).
#if defined(__x86_64__)
__attribute__((target("avx2,fma")))
#endif
double fma_chains(long n, double seed) {
  v4 x[8];
  for (int k = 0; k < 8; ++k) x[k] = v4{seed + k, seed - k, seed * 0.5 + k, seed * 0.25 - k};
  const v4 m = {0.9999999, 0.9999998, 0.9999997, 0.9999996}, c = {1e-7, 2e-7, 3e-7, 4e-7};
  for (long i = 0; i < n; ++i)
    for (int k = 0; k < 8; ++k) x[k] = x[k] * m + c;
  double s = 0;
  for (int k = 0; k < 8; ++k) s += x[k][0] + x[k][1] + x[k][2] + x[k][3];
  return s;
}

constexpr double kFlopsPerPass = 8 * 4 * 2;

}  // namespace

int main(int argc, char** argv) {
  return frag::run_tool("bench_flops", [&]() -> int {
    double seconds = 0.5;
    int rounds = 5;
    CLI::App app{"bench_flops: double-precision multiply-add throughput on 1 and 2 threads, from registers only (a "
                 "benchmark: it prints its figures, asserts nothing)"};
    app.add_option("seconds", seconds, "seconds per round on one thread (default 0.5)")->check(CLI::PositiveNumber);
    app.add_option("rounds", rounds, "rounds of each thread count, interleaved (default 5)")->check(CLI::PositiveNumber);
    frag::parse_command_line(app, argc, argv);
    // Calibrate the pass count to about `seconds` on one thread.
    long n = 1 << 20;
    volatile double sink = 0;
    for (;;) {
      const double t0 = omp_get_wtime();
      sink = sink + fma_chains(n, 1.0);
      const double t = omp_get_wtime() - t0;
      if (t > 0.05) {
        n = static_cast<long>(static_cast<double>(n) * seconds / t);
        break;
      }
      n *= 4;
    }
    std::vector<double> rate[2];  // GFLOP/s, 1 and 2 threads
    for (int r = 0; r < rounds; ++r)
      for (int threads : {1, 2}) {
        double acc = 0;
        const double t0 = omp_get_wtime();
#pragma omp parallel num_threads(threads) reduction(+ : acc)
        acc += fma_chains(n, 1.0 + omp_get_thread_num());
        const double t = omp_get_wtime() - t0;
        sink = sink + acc;
        rate[threads - 1].push_back(threads * kFlopsPerPass * static_cast<double>(n) / t * 1e-9);
      }
    for (auto& v : rate) std::sort(v.begin(), v.end());
    const double med1 = rate[0][rate[0].size() / 2], med2 = rate[1][rate[1].size() / 2];
    std::printf("multiply-add, 1 thread: best %.2f GFLOP/s, median %.2f\n", rate[0].back(), med1);
    std::printf("multiply-add, 2 threads: best %.2f GFLOP/s, median %.2f\n", rate[1].back(), med2);
    std::printf("2 threads / 1 thread: %.2f on the medians, %.2f on the best rounds (%d rounds each, %.2g passes per "
                "thread a round)\n",
                med2 / med1, rate[1].back() / rate[0].back(), rounds, static_cast<double>(n));
    return 0;
  });
}
