// Running a job on a Slurm cluster: `ikeer submit` turns a job into two batch scripts and
// submits them — an array job whose task I runs `ikeer run --shard I/N`, and a merge job that
// runs `ikeer merge` once every task has ended (`--dependency=afterany:<array job>`, so a failed
// or cancelled task never leaves it waiting; merge then reports the run as incomplete).
//
// The scripts are plain text built here, so they can be checked without a cluster:
//
//   OUT/slurm/array.sh    #SBATCH --array=0-(N-1), job name, --cpus-per-task, logs in
//                         OUT/logs/slurm-%A_%a.out; runs `ikeer run CONFIG --out OUT
//                         --shard $SLURM_ARRAY_TASK_ID/N --threads C [--set k=v ...]`
//   OUT/slurm/merge.sh    logs in OUT/logs/slurm-merge-%j.out; runs `ikeer merge OUT`
//
// Every path and argument is quoted for the shell (and `#SBATCH` values the way sbatch reads
// them), so folders with spaces or quotes work. N is written into the script, not taken from
// Slurm, so re-running one task (`sbatch --array=2 OUT/slurm/array.sh`) processes shard 2/N.
// Submitting again into the same folder resumes: finished tasks exit at once, unfinished ones
// continue from their ledgers.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ikeer::curation {

// What to submit. Paths are absolute.
struct SlurmJobSpec {
  std::string ikeer_binary;            // the executable the tasks run
  std::string config_file;             // the job file
  std::vector<std::string> overrides;  // --set key.path=value, passed to every task
  std::string out_dir;                 // the run's output folder
  std::string work_dir;   // the tasks start here (relative --set paths resolve against it)
  std::string job_name;   // the job's `name:`; Slurm job names are derived from it
  int tasks = 1;          // array size N: task I runs --shard I/N
  int cpus_per_task = 1;  // Slurm CPUs per task, and each task's --threads
  std::string partition;  // empty: the cluster's default partition
  std::string time;       // time limit per job (Slurm syntax, e.g. 4:00:00); empty: default
};

// Throws Error naming the field when the spec cannot be expressed as scripts (relative paths,
// tasks < 1, a partition or time that is not a single plain word, an output folder whose path
// Slurm's log file patterns cannot hold: newline or backslash).
void CheckSlurmJobSpec(const SlurmJobSpec& spec);

std::filesystem::path ArrayScriptPath(const SlurmJobSpec& spec);  // OUT/slurm/array.sh
std::filesystem::path MergeScriptPath(const SlurmJobSpec& spec);  // OUT/slurm/merge.sh

// The scripts' text (bash). CheckSlurmJobSpec first.
std::string ArrayScript(const SlurmJobSpec& spec);
std::string MergeScript(const SlurmJobSpec& spec);

// The sbatch command lines (argv, run without a shell): the array first, then the merge job
// depending on the array's job id.
std::vector<std::string> ArraySubmitCommand(const SlurmJobSpec& spec, const std::string& sbatch);
std::vector<std::string> MergeSubmitCommand(const SlurmJobSpec& spec, const std::string& sbatch,
                                            const std::string& array_job_id);

// `word` as one POSIX shell word: unchanged when it holds only characters the shell never
// interprets, else single-quoted ('\'' for a quote). Survives `sh -c` exactly, newlines too.
std::string ShellQuote(const std::string& word);
// argv as a shell command line (ShellQuote of each word, space-separated).
std::string ShellCommandLine(const std::vector<std::string>& argv);

// A value for an `#SBATCH --opt=VALUE` line: double-quoted, inner `"` escaped, which is how
// sbatch's script parser groups words (it does not honour shell backslash-escapes of spaces).
std::string SbatchQuote(const std::string& value);
// `path` with `%` doubled, so Slurm's filename patterns (%A, %a, %j) leave it as it is.
std::string EscapeSlurmPattern(const std::string& path);

// The job id in `sbatch --parsable` output ("123" or "123;cluster", newline-terminated).
// Throws Error when there is none.
std::string ParseSbatchJobId(const std::string& output);

// The absolute path of executable `name` found on $PATH, or empty.
std::string FindOnPath(const std::string& name);

struct ProgramResult {
  int exit_code = -1;  // the program's exit status; 128 + signal when it was killed
  std::string output;  // its standard output (standard error is passed through)
};
// Runs argv[0] (looked up on $PATH) with argv, without a shell. Throws Error if it cannot start.
ProgramResult RunProgram(const std::vector<std::string>& argv);

struct SlurmSubmission {
  std::string array_job_id;
  std::string merge_job_id;
};

// Writes both scripts into OUT/slurm/, creates OUT/logs/ (Slurm does not create log folders),
// submits the array and then the merge job with `sbatch` (a path or a name on $PATH). Throws
// Error with sbatch's exit status if a submission fails; when only the merge submission fails,
// the message names the array job that is already queued.
SlurmSubmission SubmitToSlurm(const SlurmJobSpec& spec, const std::string& sbatch);

}  // namespace ikeer::curation
