#include "tools/ikeer/bench_process.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <system_error>

#include "io/error.h"

namespace ikeer::bench {
namespace {

namespace fs = std::filesystem;

double Seconds(const timeval& tv) {
  return static_cast<double>(tv.tv_sec) + 1e-6 * static_cast<double>(tv.tv_usec);
}

}  // namespace

fs::path SelfExecutable() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("bench: cannot read /proc/self/exe: " + ec.message());
  return self;
}

double SelfRssMb() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // "... kB"
  }
  return 0.0;
}

ChildRun RunChild(const std::vector<std::string>& args, const fs::path& log_file) {
  // Everything the child needs is prepared before fork: after it, only async-signal-safe calls.
  const std::string exe = SelfExecutable().string();
  std::vector<std::string> storage;
  storage.push_back(exe);
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : storage) argv.push_back(s.data());
  argv.push_back(nullptr);
  const int log = open(log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log < 0)
    throw Error("bench: cannot write " + log_file.string() + ": " + std::strerror(errno));
  const int null = open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (null < 0) {
    close(log);
    throw Error(std::string("bench: cannot open /dev/null: ") + std::strerror(errno));
  }

  ChildRun run;
  run.parent_rss_mb = SelfRssMb();
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    // dup2 clears FD_CLOEXEC on the copies, so only 0, 1 and 2 survive the exec.
    if (dup2(null, 0) < 0 || dup2(log, 1) < 0 || dup2(log, 2) < 0) _exit(127);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  const int fork_errno = errno;
  close(log);
  close(null);
  if (pid < 0) throw Error("bench: cannot start " + exe + ": " + std::strerror(fork_errno));
  int status = 0;
  rusage ru{};
  pid_t waited = 0;
  do {
    waited = wait4(pid, &status, 0, &ru);
  } while (waited < 0 && errno == EINTR);
  const auto end = std::chrono::steady_clock::now();
  if (waited != pid) throw Error("bench: wait4 on " + exe + " failed: " + std::strerror(errno));

  run.wall_s = std::chrono::duration<double>(end - start).count();
  run.user_s = Seconds(ru.ru_utime);
  run.sys_s = Seconds(ru.ru_stime);
  run.peak_rss_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;
  if (WIFEXITED(status)) {
    run.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    run.exit_code = 128 + WTERMSIG(status);
  }
  return run;
}

}  // namespace ikeer::bench
