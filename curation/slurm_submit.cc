#include "curation/slurm_submit.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "curation/run_layout.h"
#include "io/atomic_file.h"
#include "io/error.h"

extern char** environ;

namespace ikeer::curation {
namespace {

namespace fs = std::filesystem;

// Characters no POSIX shell gives a meaning to inside a word.
bool ShellSafe(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
         (c != '\0' && std::strchr("_@%+=:,./-", c) != nullptr);
}

// A word for an #SBATCH line that needs no quoting and cannot start another option.
bool PlainWord(const std::string& s, const char* extra) {
  if (s.empty() || s[0] == '-') return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    (c != '\0' && std::strchr(extra, c) != nullptr);
    if (!ok) return false;
  }
  return true;
}

// Slurm job names: the job's name with anything unusual replaced, prefixed so they are
// recognisable in squeue.
std::string SlurmJobName(const SlurmJobSpec& spec, const std::string& suffix) {
  std::string name = "ikeer";
  if (!spec.job_name.empty()) name += "-";
  for (char c : spec.job_name) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '_' || c == '-';
    name += keep ? c : '_';
  }
  return name + suffix;
}

// The job's name for a comment line: control characters (a newline would end the comment and
// turn the rest into a command) become '?'.
std::string CommentText(const std::string& text) {
  std::string out;
  for (char c : text) out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
  return out;
}

fs::path LogsDir(const SlurmJobSpec& spec) { return RunLayout{spec.out_dir}.logs_dir(); }

// The #SBATCH lines both jobs share after their name.
void CommonDirectives(const SlurmJobSpec& spec, std::ostringstream* s) {
  if (!spec.partition.empty()) *s << "#SBATCH --partition=" << spec.partition << "\n";
  if (!spec.time.empty()) *s << "#SBATCH --time=" << spec.time << "\n";
}

void Prologue(const SlurmJobSpec& spec, std::ostringstream* s) {
  // Relative --set paths were meant relative to where `ikeer submit` ran.
  *s << "set -euo pipefail\n"
     << "cd " << ShellQuote(spec.work_dir) << "\n";
}

}  // namespace

void CheckSlurmJobSpec(const SlurmJobSpec& spec) {
  const std::pair<const char*, const std::string*> paths[] = {{"ikeer binary", &spec.ikeer_binary},
                                                              {"config", &spec.config_file},
                                                              {"--out", &spec.out_dir},
                                                              {"working folder", &spec.work_dir}};
  for (const auto& [what, path] : paths) {
    Check(!path->empty() && fs::path(*path).is_absolute(),
          std::string(what) + ": '" + *path + "' is not an absolute path");
  }
  Check(spec.tasks >= 1, "--tasks: " + std::to_string(spec.tasks) + " is not a task count (>= 1)");
  Check(spec.cpus_per_task >= 1,
        "--cpus-per-task: " + std::to_string(spec.cpus_per_task) + " is not a CPU count (>= 1)");
  Check(spec.partition.empty() || PlainWord(spec.partition, "_.,-"),
        "--partition: '" + spec.partition + "' is not a partition name (letters, digits, _ . , -)");
  Check(spec.time.empty() || PlainWord(spec.time, ":-"),
        "--time: '" + spec.time + "' is not a Slurm time limit (e.g. 90, 4:00:00, 1-12:00:00)");
  // Slurm writes the logs there: a backslash switches its %-patterns off entirely, and an
  // #SBATCH line cannot hold a newline.
  Check(spec.out_dir.find_first_of("\\\n") == std::string::npos,
        "--out: '" + spec.out_dir +
            "': Slurm log file names cannot hold a backslash or newline; choose another folder");
}

fs::path ArrayScriptPath(const SlurmJobSpec& spec) {
  return fs::path(spec.out_dir) / "slurm" / "array.sh";
}
fs::path MergeScriptPath(const SlurmJobSpec& spec) {
  return fs::path(spec.out_dir) / "slurm" / "merge.sh";
}

std::string ArrayScript(const SlurmJobSpec& spec) {
  CheckSlurmJobSpec(spec);
  const std::string n = std::to_string(spec.tasks);
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# ikeer job '" << CommentText(spec.job_name)
    << "' as a Slurm array: task I curates shard I/" << n << ".\n"
    << "# Written by `ikeer submit`. Submitting again resumes (finished tasks exit at once,\n"
    << "# the others continue from their ledgers); `sbatch --array=I` re-runs task I alone.\n"
    << "#SBATCH --job-name=" << SlurmJobName(spec, "") << "\n"
    << "#SBATCH --array=0-" << spec.tasks - 1 << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=" << spec.cpus_per_task << "\n";
  CommonDirectives(spec, &s);
  s << "#SBATCH --output="
    << SbatchQuote(EscapeSlurmPattern((LogsDir(spec) / "slurm-").string()) + "%A_%a.out") << "\n";
  Prologue(spec, &s);
  std::vector<std::string> run = {spec.ikeer_binary, "run", spec.config_file, "--out",
                                  spec.out_dir};
  s << "exec " << ShellCommandLine(run) << " --shard \"${SLURM_ARRAY_TASK_ID}/" << n << "\""
    << " --threads " << spec.cpus_per_task;
  for (const std::string& o : spec.overrides) s << " --set " << ShellQuote(o);
  s << "\n";
  return s.str();
}

std::string MergeScript(const SlurmJobSpec& spec) {
  CheckSlurmJobSpec(spec);
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Merges the " << spec.tasks << " task(s) of ikeer job '" << CommentText(spec.job_name)
    << "' into the run's global listings.\n"
    << "# Submitted with --dependency=afterany:<array job>: it runs once every task has ended,\n"
    << "# however it ended, and exits 1 naming the unfinished tasks if the run is incomplete.\n"
    << "#SBATCH --job-name=" << SlurmJobName(spec, "-merge") << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=1\n";
  CommonDirectives(spec, &s);
  s << "#SBATCH --output="
    << SbatchQuote(EscapeSlurmPattern((LogsDir(spec) / "slurm-merge-").string()) + "%j.out")
    << "\n";
  Prologue(spec, &s);
  s << "exec " << ShellCommandLine({spec.ikeer_binary, "merge", spec.out_dir}) << "\n";
  return s.str();
}

std::vector<std::string> ArraySubmitCommand(const SlurmJobSpec& spec, const std::string& sbatch) {
  return {sbatch, "--parsable", ArrayScriptPath(spec).string()};
}

std::vector<std::string> MergeSubmitCommand(const SlurmJobSpec& spec, const std::string& sbatch,
                                            const std::string& array_job_id) {
  return {sbatch, "--parsable", "--dependency=afterany:" + array_job_id,
          MergeScriptPath(spec).string()};
}

std::string ShellQuote(const std::string& word) {
  bool safe = !word.empty();
  for (char c : word) safe = safe && ShellSafe(c);
  if (safe) return word;
  std::string out = "'";
  for (char c : word) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string ShellCommandLine(const std::vector<std::string>& argv) {
  std::string out;
  for (const std::string& a : argv) {
    if (!out.empty()) out += ' ';
    out += ShellQuote(a);
  }
  return out;
}

std::string SbatchQuote(const std::string& value) {
  std::string out = "\"";
  for (char c : value) {
    if (c == '"') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string EscapeSlurmPattern(const std::string& path) {
  std::string out;
  for (char c : path) {
    out += c;
    if (c == '%') out += '%';
  }
  return out;
}

std::string ParseSbatchJobId(const std::string& output) {
  std::string id;
  for (char c : output) {
    if (c < '0' || c > '9') break;
    id += c;
  }
  const char next = id.size() < output.size() ? output[id.size()] : '\n';
  Check(!id.empty() && (next == '\n' || next == ';' || next == '\r'),
        "sbatch --parsable printed '" + output + "', not a job id");
  return id;
}

std::string FindOnPath(const std::string& name) {
  if (name.find('/') != std::string::npos) {
    return ::access(name.c_str(), X_OK) == 0 ? fs::absolute(name).string() : "";
  }
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / name;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0) {
      return fs::absolute(candidate).string();
    }
  }
  return "";
}

ProgramResult RunProgram(const std::vector<std::string>& argv) {
  Check(!argv.empty(), "RunProgram: empty command");
  int fds[2];
  Check(::pipe(fds) == 0, argv[0] + ": cannot create a pipe: " + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[1]);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = ::posix_spawnp(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (rc != 0) {
    ::close(fds[0]);
    throw Error(argv[0] + ": cannot run: " + std::strerror(rc));
  }
  ProgramResult result;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof(buf));
    if (n > 0) {
      result.output.append(buf, static_cast<size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

SlurmSubmission SubmitToSlurm(const SlurmJobSpec& spec, const std::string& sbatch) {
  const std::string array_script = ArrayScript(spec);
  const std::string merge_script = MergeScript(spec);
  fs::create_directories(LogsDir(spec));
  io::WriteFileAtomically(ArrayScriptPath(spec), array_script);
  io::WriteFileAtomically(MergeScriptPath(spec), merge_script);
  for (const fs::path& p : {ArrayScriptPath(spec), MergeScriptPath(spec)}) {
    fs::permissions(p, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                    fs::perm_options::add);
  }

  SlurmSubmission s;
  const std::vector<std::string> array_cmd = ArraySubmitCommand(spec, sbatch);
  const ProgramResult array = RunProgram(array_cmd);
  Check(array.exit_code == 0, ShellCommandLine(array_cmd) + ": failed (exit " +
                                  std::to_string(array.exit_code) + "); nothing was submitted");
  s.array_job_id = ParseSbatchJobId(array.output);

  const std::vector<std::string> merge_cmd = MergeSubmitCommand(spec, sbatch, s.array_job_id);
  const ProgramResult merge = RunProgram(merge_cmd);
  const std::string queued = "; the array job " + s.array_job_id +
                             " is queued: submit the merge yourself or run `ikeer merge " +
                             spec.out_dir + "` when it has finished";
  Check(merge.exit_code == 0, ShellCommandLine(merge_cmd) + ": failed (exit " +
                                  std::to_string(merge.exit_code) + ")" + queued);
  try {
    s.merge_job_id = ParseSbatchJobId(merge.output);
  } catch (const Error& e) {
    throw Error(e.what() + queued);
  }
  return s;
}

}  // namespace ikeer::curation
