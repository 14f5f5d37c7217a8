// Progress of a run for the person watching it: a redrawn bar on a terminal (sequences,
// frames/s, ETA), plain log lines every few seconds otherwise (batch logs, Slurm output).
//
// Thread-safety: Update() is called from the runner's in-order commit path (under its lock);
// not safe for concurrent callers.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace ikeer::curation {

class Progress {
 public:
  enum class Mode { kBar, kLog, kNone };
  // "auto" chooses kBar when stderr is a terminal, kLog otherwise.
  static Mode ParseMode(const std::string& text);

  Progress(Mode mode, int64_t total_sequences, int64_t already_done);
  void Update(int64_t sequences_done, int64_t frames_done, int64_t kept, int64_t dropped,
              int64_t failed);
  void Finish();

 private:
  std::string Line(bool final) const;

  Mode mode_;
  int64_t total_;
  int64_t already_;
  int64_t done_ = 0, frames_ = 0, kept_ = 0, dropped_ = 0, failed_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
};

}  // namespace ikeer::curation
