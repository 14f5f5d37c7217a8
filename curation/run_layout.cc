#include "curation/run_layout.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

#include "io/error.h"

namespace ikeer::curation {

std::string TaskName(int task) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "task-%03d", task);
  return buf;
}

std::filesystem::path RunLayout::ledger(int task) const {
  return ledger_dir() / (TaskName(task) + ".sqlite");
}
std::filesystem::path RunLayout::task_dir(int task) const {
  return root / "tasks" / TaskName(task);
}
std::filesystem::path RunLayout::log(int task) const {
  return logs_dir() / (TaskName(task) + ".log");
}

void WriteFileAtomic(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  const std::filesystem::path tmp =
      path.parent_path() / ("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  Check(fd >= 0, tmp.string() + ": cannot create");
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      ::close(fd);
      throw Error(tmp.string() + ": write failed");
    }
    done += static_cast<size_t>(n);
  }
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  Check(synced, tmp.string() + ": fsync failed");
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  Check(!ec, path.string() + ": cannot rename into place: " + ec.message());
}

}  // namespace ikeer::curation
