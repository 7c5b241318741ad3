// A one-line progress bar on stderr, drawn only when stderr is a terminal and not quiet.
#pragma once

#include <atomic>
#include <chrono>
#include <string>

namespace doe::cli {

class Progress {
 public:
  Progress(std::string label, long total, bool quiet);
  ~Progress();
  void Update(long done);
  // Ends the line (and prints a summary line even when not drawing the bar, unless quiet).
  void Finish(const std::string& summary);
  double ElapsedSeconds() const;

 private:
  std::string label_;
  long total_;
  bool draw_, quiet_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

// From the first call on, Ctrl-C (SIGINT) and SIGTERM set the returned flag instead of ending the
// process: long work polls it and stops cleanly, leaving no half-written output.
const std::atomic<bool>* CatchInterrupts();

}  // namespace doe::cli
