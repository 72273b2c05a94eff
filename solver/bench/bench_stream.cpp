// bench_stream: the machine's memory bandwidth, measured by a STREAM-like
// triad a[i] = b[i] + s c[i] over arrays far larger than the caches, on 1 and
// 2 threads (issue #19: the physical limit against which the solver's memory
// traffic per element-cycle is set). A benchmark: it prints, asserts nothing.
//
//   bench_stream [MB per array = 256] [repetitions = 10]
// Bytes counted per element: 24 (read b, c; write a), as STREAM does; the
// write-allocate read of a that a cache without streaming stores adds (32
// bytes) is printed beside it.
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "frag/cli.h"

int main(int argc, char **argv) {
  return frag::run_tool("bench_stream", [&]() -> int {
    double mb = 256.0;
    int reps = 10;
    CLI::App app{"bench_stream: the memory bandwidth by a STREAM-like triad a "
                 "= b + s c on 1 and 2 threads (a "
                 "benchmark: it prints its figures, asserts nothing)"};
    app.add_option("mb", mb, "MB per array (default 256)")
        ->check(CLI::PositiveNumber);
    app.add_option("repetitions", reps, "timed repetitions (default 10)")
        ->check(CLI::PositiveNumber);
    frag::parse_command_line(app, argc, argv);
    const long n = static_cast<long>(mb * 1e6 / sizeof(double));
    std::vector<double> a(n), b(n), c(n);
    for (int threads : {1, 2}) {
      omp_set_num_threads(threads);
#pragma omp parallel for schedule(static)
      for (long i = 0; i < n;
           ++i) { // first touch by the thread that streams it
        a[i] = 0.0;
        b[i] = 1.0 + 1e-9 * static_cast<double>(i);
        c[i] = 2.0;
      }
      std::vector<double> t;
      const double s = 3.0;
      for (int r = 0; r < reps; ++r) {
        const double t0 = omp_get_wtime();
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; ++i)
          a[i] = b[i] + s * c[i];
        t.push_back(omp_get_wtime() - t0);
      }
      std::sort(t.begin(), t.end());
      const double best = t[0], med = t[t.size() / 2];
      std::printf("triad, %d thread%s, 3 arrays of %.0f MB: best %.2f GB/s, "
                  "median %.2f GB/s (24 B per element; "
                  "%.2f / %.2f GB/s counting the write-allocate read, 32 B)\n",
                  threads, threads == 1 ? " " : "s", mb, 24e-9 * n / best,
                  24e-9 * n / med, 32e-9 * n / best, 32e-9 * n / med);
    }
    volatile double sink = a[n / 2];
    (void)sink;
    return 0;
  });
}
