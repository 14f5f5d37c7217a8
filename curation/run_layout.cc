#include "curation/run_layout.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <system_error>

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

bool RunLayout::HasCommittedOutputs(int task) const {
  std::error_code ec;
  if (std::filesystem::exists(task_dir(task), ec)) return true;
  char tag[16];
  std::snprintf(tag, sizeof(tag), "-%03d-", task);
  std::filesystem::directory_iterator it(shards_dir(), ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    // Finished shards only ("{split}-{task}-{shard}.tar"); temporaries start with a dot.
    if (name.size() > 4 && name[0] != '.' && name.find(tag) != std::string::npos &&
        name.compare(name.size() - 4, 4, ".tar") == 0) {
      return true;
    }
  }
  return false;
}

void PrepareOutputDir(const std::filesystem::path& root) {
  std::error_code ec;
  std::filesystem::create_directories(root, ec);
  if (ec) throw Error(root.string() + ": cannot create the output folder: " + ec.message());
  if (!std::filesystem::is_directory(root, ec)) {
    throw Error(root.string() + ": exists and is not a folder");
  }
  // access(W_OK) is not enough (root passes it on a read-only mount; ACLs): create a file.
  const std::filesystem::path probe = root / (".ikeer-write-test-" + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw Error(root.string() + ": cannot write in the output folder: " + std::strerror(errno));
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

}  // namespace ikeer::curation
