#pragma once
// A progress display for long work, on stderr. Silent when stderr is not a
// terminal or when quiet is set. Updates at most ten times a second.
#include <chrono>
#include <string>

namespace frag {

class Progress {
 public:
  Progress(std::string label, double total, bool quiet);
  ~Progress();
  void update(double done, const std::string& note = "");
  void finish();

 private:
  std::string label_;
  double total_;
  bool active_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

// The quiet flag every tool shares, set from --quiet; messages that are not
// errors go through info() and are dropped when quiet.
void set_quiet(bool q);
bool quiet();
void info(const std::string& message);  // one line on stderr
void warn(const std::string& message);  // "warning: ..." on stderr, even when quiet

}  // namespace frag
