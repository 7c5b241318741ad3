#include "tools/doe/progress.h"

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>

namespace doe::cli {

Progress::Progress(std::string label, long total, bool quiet)
    : label_(std::move(label)), total_(std::max(1L, total)), draw_(!quiet && ::isatty(STDERR_FILENO)),
      quiet_(quiet), start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

Progress::~Progress() {
  if (draw_ && !finished_) std::fprintf(stderr, "\n");
}

double Progress::ElapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::Update(long done) {
  if (!draw_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const double elapsed = ElapsedSeconds();
  const double fraction = static_cast<double>(done) / static_cast<double>(total_);
  const int width = 30, filled = static_cast<int>(fraction * width);
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
  std::fprintf(stderr, "\r%s %6ld/%ld [%s%s] %3.0f%% %6.1f/s ETA %4.0fs", label_.c_str(), done, total_,
               std::string(static_cast<size_t>(filled), '=').c_str(),
               std::string(static_cast<size_t>(width - filled), ' ').c_str(), fraction * 100, rate, eta);
  std::fflush(stderr);
}

void Progress::Finish(const std::string& summary) {
  if (draw_) std::fprintf(stderr, "\n");
  finished_ = true;
  if (!quiet_ && !summary.empty()) std::fprintf(stderr, "%s\n", summary.c_str());
}

namespace {
std::atomic<bool> g_interrupted{false};
extern "C" void OnInterrupt(int) { g_interrupted.store(true); }
}  // namespace

const std::atomic<bool>* CatchInterrupts() {
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
  return &g_interrupted;
}

}  // namespace doe::cli
