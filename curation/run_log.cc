#include "curation/run_log.h"

#include <ctime>

namespace ikeer::curation {
namespace {

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

RunLog::RunLog(const std::filesystem::path& path) {
  std::filesystem::create_directories(path.parent_path());
  out_.open(path, std::ios::app);
}

void RunLog::Line(const std::string& text) {
  std::lock_guard<std::mutex> lock(mu_);
  out_ << UtcNow() << " " << text << "\n";
  out_.flush();
}

}  // namespace ikeer::curation
