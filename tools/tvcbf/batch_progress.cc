#include "tvcbf/batch_progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace tvcbf::tool {
namespace {

// "42 s", "17 min", "3.5 h"; "?" for a negative or non-finite time.
std::string FormatDuration(double s) {
  char buf[32];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 90) {
    std::snprintf(buf, sizeof(buf), "%.0f s", s);
  } else if (s < 90 * 60) {
    std::snprintf(buf, sizeof(buf), "%.0f min", s / 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%.1f h", s / 3600);
  }
  return buf;
}

}  // namespace

BatchProgress::BatchProgress(std::uint64_t total, bool enabled, const char* label)
    : total_(total), label_(label), enabled_(enabled && total > 0), tty_(isatty(STDERR_FILENO) == 1), start_(Clock::now()),
      last_(start_) {}

void BatchProgress::Tick(std::uint64_t done) {
  if (!enabled_) return;
  const Clock::time_point now = Clock::now();
  const double since_last = std::chrono::duration<double>(now - last_).count();
  const bool final = done >= total_;
  if (tty_) {
    if (!final && since_last < 0.1) return;
    Draw(done, now);
  } else {
    const std::uint64_t decile = done * 10 / total_;
    if (!final && since_last < 5.0 && decile == last_decile_) return;
    last_decile_ = decile;
    Print(done, now);
  }
  last_ = now;
}

void BatchProgress::Finish() {
  if (enabled_ && tty_ && drawn_) std::fputs("\n", stderr);
  drawn_ = false;
}

double BatchProgress::Rate(std::uint64_t done, Clock::time_point now) const {
  const double t = std::chrono::duration<double>(now - start_).count();
  return t > 0 ? static_cast<double>(done) / t : 0.0;
}

std::string BatchProgress::Eta(std::uint64_t done, double rate) const {
  return rate > 0 ? FormatDuration(static_cast<double>(total_ - done) / rate) : "?";
}

void BatchProgress::Draw(std::uint64_t done, Clock::time_point now) {
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(kWidth * done / total_);
  const double rate = Rate(done, now);
  std::string bar(filled, '#');
  bar.append(kWidth - filled, '.');
  std::fprintf(stderr, "\rbatch [%s] %llu/%llu  %.1f runs/s  ETA %s\x1b[K", bar.c_str(),
               static_cast<unsigned long long>(done), static_cast<unsigned long long>(total_), rate,
               Eta(done, rate).c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void BatchProgress::Print(std::uint64_t done, Clock::time_point now) {
  const double rate = Rate(done, now);
  std::fprintf(stderr, "%s: %llu/%llu runs, %.1f runs/s, %s left\n", label_, static_cast<unsigned long long>(done),
               static_cast<unsigned long long>(total_), rate, Eta(done, rate).c_str());
  std::fflush(stderr);
}

}  // namespace tvcbf::tool
