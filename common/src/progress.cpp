// Progress display and messages: see frag/progress.h.
#include "frag/progress.h"

#include <unistd.h>

#include <cstdio>
#include <iostream>

namespace frag {
namespace {
bool g_quiet = false;
}

void set_quiet(bool q) { g_quiet = q; }
bool quiet() { return g_quiet; }
void info(const std::string& m) {
  if (!g_quiet) std::cerr << m << '\n';
}
void warn(const std::string& m) { std::cerr << "warning: " << m << '\n'; }

Progress::Progress(std::string label, double total, bool q)
    : label_(std::move(label)), total_(total), active_(!q && !g_quiet && ::isatty(2)) {
  start_ = last_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { finish(); }

void Progress::update(double done, const std::string& note) {
  if (!active_) return;
  auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  double frac = total_ > 0 ? done / total_ : 0;
  double el = std::chrono::duration<double>(now - start_).count();
  std::fprintf(stderr, "\r%s %5.1f%%  %.0f s  %s\033[K", label_.c_str(), 100 * frac, el, note.c_str());
  std::fflush(stderr);
}

void Progress::finish() {
  if (!active_ || finished_) return;
  finished_ = true;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
}

}  // namespace frag
