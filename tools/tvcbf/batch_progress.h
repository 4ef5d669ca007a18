#pragma once
// The progress of `tvcbf batch` on stderr. On a terminal: one line redrawn in
// place (bar, done/total, rate, ETA), at most every 100 ms. Otherwise: a
// plain line every 5 s or every 10 % of the runs, and at the end.

#include <chrono>
#include <cstdint>
#include <string>

namespace tvcbf::tool {

/// Not thread-safe: the caller serialises Tick().
class BatchProgress {
 public:
  using Clock = std::chrono::steady_clock;

  /// `total` runs; nothing is shown unless `enabled` and total > 0.
  BatchProgress(std::uint64_t total, bool enabled, const char* label = "batch");

  /// `done` runs have finished.
  void Tick(std::uint64_t done);
  /// Ends the terminal line (after the final Tick, or on an error).
  void Finish();

 private:
  double Rate(std::uint64_t done, Clock::time_point now) const;
  std::string Eta(std::uint64_t done, double rate) const;
  void Draw(std::uint64_t done, Clock::time_point now);
  void Print(std::uint64_t done, Clock::time_point now);

  std::uint64_t total_;
  const char* label_;  // "batch" or "sweep": the plain lines' prefix
  bool enabled_, tty_;
  bool drawn_ = false;
  std::uint64_t last_decile_ = 0;
  Clock::time_point start_, last_;
};

}  // namespace tvcbf::tool
