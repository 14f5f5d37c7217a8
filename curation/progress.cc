#include "curation/progress.h"

#include <unistd.h>

#include <cmath>

namespace ikeer::curation {

Progress::Mode Progress::ParseMode(const std::string& text) {
  if (text == "bar") return Mode::kBar;
  if (text == "log") return Mode::kLog;
  if (text == "none") return Mode::kNone;
  return ::isatty(STDERR_FILENO) ? Mode::kBar : Mode::kLog;
}

Progress::Progress(Mode mode, int64_t total, int64_t already)
    : mode_(mode), total_(total), already_(already) {
  start_ = last_print_ = std::chrono::steady_clock::now();
}

namespace {
std::string Duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char buf[32];
  const int64_t t = static_cast<int64_t>(s + 0.5);
  if (t >= 3600) {
    std::snprintf(buf, sizeof(buf), "%lldh%02lldm", static_cast<long long>(t / 3600),
                  static_cast<long long>((t / 60) % 60));
  } else {
    std::snprintf(buf, sizeof(buf), "%lldm%02llds", static_cast<long long>(t / 60),
                  static_cast<long long>(t % 60));
  }
  return buf;
}
}  // namespace

std::string Progress::Line(bool final) const {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fps = elapsed > 0 ? frames_ / elapsed : 0;
  const int64_t todo = total_ - already_;
  const double eta = done_ > 0 ? elapsed * (todo - done_) / done_ : NAN;
  char buf[256];
  std::string bar;
  if (mode_ == Mode::kBar) {
    const int width = 24;
    const int filled = todo > 0 ? static_cast<int>(width * done_ / todo) : width;
    bar = "[" + std::string(filled, '#') + std::string(width - filled, '.') + "] ";
  }
  std::snprintf(buf, sizeof(buf),
                "%s%lld/%lld sequences  %.0f frames/s  kept %lld  dropped %lld  failed %lld  %s %s",
                bar.c_str(), static_cast<long long>(already_ + done_),
                static_cast<long long>(total_), fps, static_cast<long long>(kept_),
                static_cast<long long>(dropped_), static_cast<long long>(failed_),
                final ? "elapsed" : "ETA", Duration(final ? elapsed : eta).c_str());
  return buf;
}

void Progress::Update(int64_t done, int64_t frames, int64_t kept, int64_t dropped, int64_t failed) {
  done_ = done;
  frames_ = frames;
  kept_ = kept;
  dropped_ = dropped;
  failed_ = failed;
  if (mode_ == Mode::kNone) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (mode_ == Mode::kBar && since >= 0.2) {
    std::fprintf(stderr, "\r%s\033[K", Line(false).c_str());
    last_print_ = now;
  } else if (mode_ == Mode::kLog && since >= 10.0) {
    std::fprintf(stderr, "progress: %s\n", Line(false).c_str());
    last_print_ = now;
  }
}

void Progress::Finish() {
  if (mode_ == Mode::kNone) return;
  if (mode_ == Mode::kBar) {
    std::fprintf(stderr, "\r%s\033[K\n", Line(true).c_str());
  } else {
    std::fprintf(stderr, "progress: %s\n", Line(true).c_str());
  }
}

}  // namespace ikeer::curation
