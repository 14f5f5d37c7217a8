#include "common/memory_cap.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <typeinfo>

#include "io/error.h"

#if defined(__SANITIZE_ADDRESS__)
#define IKEER_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define IKEER_UNDER_ASAN 1
#endif
#endif

namespace ikeer::testing {
namespace {

// Current virtual and resident size from /proc/self/statm (pages).
void SelfSize(int64_t* vm_bytes, int64_t* rss_bytes) {
  std::ifstream statm("/proc/self/statm");
  int64_t vm = 0, rss = 0;
  statm >> vm >> rss;
  const int64_t page = ::sysconf(_SC_PAGESIZE);
  *vm_bytes = vm * page;
  *rss_bytes = rss * page;
}

void WriteAll(int fd, const std::string& s) {
  size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(fd, s.data() + done, s.size() - done);
    if (n <= 0) return;
    done += static_cast<size_t>(n);
  }
}

}  // namespace

CappedResult RunUnderMemoryCap(const std::function<std::string()>& body, int64_t extra_bytes,
                               int timeout_s) {
  int fds[2];
  if (::pipe(fds) != 0) return {CappedResult::kKilled, "pipe failed", 0, 0, false};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    int64_t vm = 0, rss0 = 0;
    SelfSize(&vm, &rss0);
    bool capped = false;
#ifndef IKEER_UNDER_ASAN
    rlimit cap{static_cast<rlim_t>(vm + extra_bytes), static_cast<rlim_t>(vm + extra_bytes)};
    capped = ::setrlimit(RLIMIT_AS, &cap) == 0;
#endif
    ::alarm(static_cast<unsigned>(timeout_s));
    char outcome = 'R';
    std::string message;
    try {
      message = body();
    } catch (const ikeer::Error& e) {
      outcome = 'E';
      message = e.what();
    } catch (const std::exception& e) {
      outcome = 'O';
      message = std::string(typeid(e).name()) + ": " + e.what();
    }
    rusage usage{};
    ::getrusage(RUSAGE_SELF, &usage);
    const int64_t growth = static_cast<int64_t>(usage.ru_maxrss) * 1024 - rss0;
    WriteAll(fds[1], std::string(1, outcome) + (capped ? "1" : "0") + std::to_string(growth) +
                         "\n" + message);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string text;
  char buf[4096];
  ssize_t n;
  while ((n = ::read(fds[0], buf, sizeof(buf))) > 0) text.append(buf, static_cast<size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  CappedResult r;
  if (WIFSIGNALED(status) || text.size() < 3) {
    r.outcome = CappedResult::kKilled;
    r.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    r.message = text;
    return r;
  }
  r.outcome = text[0] == 'R'   ? CappedResult::kReturned
              : text[0] == 'E' ? CappedResult::kError
                               : CappedResult::kOtherException;
  r.cap_applied = text[1] == '1';
  const size_t nl = text.find('\n');
  r.rss_growth = std::stoll(text.substr(2, nl - 2));
  r.message = text.substr(nl + 1);
  return r;
}

std::string Describe(const CappedResult& r) {
  const char* what[] = {"returned", "ikeer::Error", "another exception", "killed"};
  std::string s = std::string(what[r.outcome]) + ": " + r.message;
  if (r.outcome == CappedResult::kKilled) {
    s += r.signal == SIGALRM ? " (watchdog: too slow)"
                             : " (signal " + std::to_string(r.signal) + ")";
  }
  s += "; peak RSS growth " + std::to_string(r.rss_growth >> 20) + " MiB" +
       (r.cap_applied ? "" : " (no address-space cap: sanitizer build)");
  return s;
}

}  // namespace ikeer::testing
