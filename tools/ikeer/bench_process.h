// `ikeer bench`: running this same executable as a child process and measuring it from outside
// — wall time from the parent, CPU time and peak resident memory from wait4()'s rusage.
//
//   const ChildRun r = RunChild({"run", job, "--threads", "2"}, work / "run.log");
//   if (r.exit_code != 0) ...;   r.wall_s;  r.peak_rss_mb;
//
// Peak memory caveat: Linux keeps a process's high-water RSS across execve, so a child's
// ru_maxrss starts from the address space it had before exec — the parent's whole peak with
// posix_spawn/vfork (which share it), the parent's current RSS with fork (a copy). RunChild
// therefore forks, and records that floor (parent_rss_mb); the bench spawns its children while
// it is still small. A child figure at or near the floor says nothing about the child.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ikeer::bench {

struct ChildRun {
  int exit_code = -1;  // the child's exit status; 128 + signal when a signal ended it
  double wall_s = 0.0;
  double user_s = 0.0;
  double sys_s = 0.0;
  double peak_rss_mb = 0.0;    // ru_maxrss / 1024 (MiB)
  double parent_rss_mb = 0.0;  // this process's RSS when it forked the child (MiB): the floor
  double cpu_s() const { return user_s + sys_s; }
};

// The running executable (/proc/self/exe, resolved). Throws Error when it cannot be read.
std::filesystem::path SelfExecutable();

// Runs SelfExecutable() with `args` (argv[1...]), stdin from /dev/null, stdout and stderr into
// `log_file` (created or truncated), and waits for it. Throws Error when it cannot be started.
ChildRun RunChild(const std::vector<std::string>& args, const std::filesystem::path& log_file);

// This process's resident set size now (/proc/self/status VmRSS, MiB; 0 if unreadable).
double SelfRssMb();

}  // namespace ikeer::bench
