// `ikeer bench`: how fast ikeer curates, on this machine, against its targets and a peer.
//
// For the demo corpus at each size (--sizes, clean sequences of --seconds): frames/s per core
// of `ik_init` and `ikeer_refine` (in-process, single thread, tools/ikeer/bench_stages.h), of
// the whole pipeline (the main job run as a child `ikeer run` at 1 and 2 threads; scaling; peak
// RSS from wait4, tools/ikeer/bench_process.h) and of orocos-KDL's position IK on ik_init's
// limb targets (tools/ikeer/bench_kdl.h), and the pipeline at 1 thread again without the
// feasibility terms (ik_init and refinement self-collision, swing clearance; bench_report.h),
// printed as a table; --json writes the figures (tools/ikeer/bench_report.h). No figure is checked
// here: the targets are printed beside them.
//
// The pipeline is the job file's own stage list (default: the shipped configs/demo.yaml, looked
// up in the working directory and above the executable), with corpus.path and the output folder
// pointed into the work folder, so the bench follows the main job as it changes.
//
// Order matters for the memory figures: the corpora are written by a child `ikeer
// make-demo-corpus` and the pipeline runs happen before the in-process timings, so this process
// is still small when it forks them (a child's ru_maxrss starts from the RSS it inherits; see
// bench_process.h).
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "curation/builtins/builtin_stages.h"
#include "curation/core/diagnostics.h"
#include "curation/core/stage_registry.h"
#include "curation/job_config.h"
#include "curation/runner.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/json_file.h"
#include "retarget/stages/losses/loss_registry.h"
#include "tools/ikeer/bench_process.h"
#include "tools/ikeer/bench_report.h"
#include "tools/ikeer/bench_stages.h"
#include "tools/ikeer/command.h"
#include "tools/ikeer/demo_corpus.h"

namespace {

using namespace ikeer;
namespace fs = std::filesystem;

struct Args {
  std::string sizes = "6,24";
  double seconds = 60.0;
  uint64_t seed = 7;
  std::string job;
  std::string json;
  std::string work;
};

std::vector<int> ParseSizes(const std::string& text) {
  std::vector<int> sizes;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    size_t used = 0;
    int n = 0;
    try {
      n = std::stoi(item, &used);
    } catch (...) {
      used = 0;
    }
    if (used == 0 || used != item.size() || n < 1 || n > demo::kMaxDemoSequences) {
      throw Error("--sizes: '" + item + "' is not a sequence count in [1, " +
                  std::to_string(demo::kMaxDemoSequences) + "] (expected e.g. 6,24)");
    }
    if (std::find(sizes.begin(), sizes.end(), n) != sizes.end()) {
      throw Error("--sizes: " + std::to_string(n) + " is given twice");
    }
    sizes.push_back(n);
  }
  if (sizes.empty()) throw Error("--sizes: no size given (expected e.g. 6,24)");
  return sizes;
}

// --job, or the shipped main job: configs/demo.yaml in the working directory or in a folder
// above the executable (a build folder inside the checkout).
fs::path ResolveJob(const std::string& job) {
  if (!job.empty()) {
    if (!fs::is_regular_file(job)) throw Error("--job: no such file: " + job);
    return fs::absolute(job).lexically_normal();
  }
  const fs::path rel = fs::path("configs") / "demo.yaml";
  std::vector<fs::path> tried = {fs::current_path() / rel};
  for (fs::path dir = bench::SelfExecutable().parent_path(); !dir.empty();
       dir = dir.parent_path()) {
    tried.push_back(dir / rel);
    if (dir == dir.root_path()) break;
  }
  for (const fs::path& p : tried) {
    if (fs::is_regular_file(p)) return p.lexically_normal();
  }
  throw Error("no --job given and " + rel.string() +
              " is neither in the working directory nor above the executable; pass --job FILE");
}

// Loads the job once as `ikeer run` would, so a bad job stops the bench before any work.
void ValidateJob(const fs::path& job, const fs::path& work) {
  // The corpus is made later; only the job file, its plug-ins, robot and retarget are checked.
  curation::OpenJobOptions o{
      job.string(), {"corpus.path=" + (work / "corpus").string()}, (work / "out").string()};
  o.open_corpus = false;
  curation::OpenJob(curation::BuiltinRegistries(), o);
}

// Whether the job's refinement has the terms kPlainOverrides switch off (the overrides apply).
bool HasPlainTerms(const fs::path& job, const fs::path& work) {
  std::vector<std::string> sets = {"corpus.path=" + (work / "corpus").string()};
  sets.insert(sets.end(), bench::kPlainOverrides.begin(), bench::kPlainOverrides.end());
  curation::OpenJobOptions o{job.string(), sets, (work / "out").string()};
  o.open_corpus = false;
  try {
    curation::OpenJob(curation::BuiltinRegistries(), o);
    return true;
  } catch (const curation::ConfigError&) {
    return false;
  }
}

// The work folder: --work (kept), or a fresh temporary one removed when the bench ends.
class WorkDir {
 public:
  explicit WorkDir(const std::string& given) {
    if (!given.empty()) {
      path_ = fs::absolute(given).lexically_normal();
      fs::create_directories(path_);
      return;
    }
    std::string tmpl = (fs::temp_directory_path() / "ikeer-bench-XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) throw Error("bench: cannot create a folder " + tmpl);
    path_ = tmpl;
    owned_ = true;
  }
  ~WorkDir() {
    std::error_code ec;
    if (owned_) fs::remove_all(path_, ec);
  }
  WorkDir(const WorkDir&) = delete;
  WorkDir& operator=(const WorkDir&) = delete;
  const fs::path& path() const { return path_; }
  bool owned() const { return owned_; }

 private:
  fs::path path_;
  bool owned_ = false;
};

std::string Tail(const fs::path& log, size_t lines) {
  std::ifstream in(log);
  std::vector<std::string> all;
  for (std::string line; std::getline(in, line);) all.push_back(line);
  std::string out;
  for (size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) {
    out += "\n  " + all[i];
  }
  return out;
}

int64_t CorpusFrames(const fs::path& corpus) {
  const nlohmann::json truth = io::ReadJsonFile(corpus / "defects.json");
  int64_t frames = 0;
  for (const auto& s : truth.at("sequences")) frames += s.at("frames").get<int64_t>();
  return frames;
}

class Stopwatch {
 public:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

int RunBench(const Args& args) {
  std::vector<int> sizes;
  demo::DemoCorpusOptions corpus_options;
  fs::path job;
  try {
    sizes = ParseSizes(args.sizes);
    corpus_options.sequences = *std::max_element(sizes.begin(), sizes.end());
    corpus_options.seconds = args.seconds;
    corpus_options.seed = args.seed;
    corpus_options.defect_fraction = 0.0;
    corpus_options.out_dir = "unused";
    demo::ValidateDemoCorpusOptions(corpus_options);
    job = ResolveJob(args.job);
  } catch (const Error& e) {
    std::cerr << "ikeer bench: " << e.what() << "\n";
    return cli::kExitConfigError;
  }
  const WorkDir work(args.work);
  try {
    ValidateJob(job, work.path());
  } catch (const curation::ConfigError& e) {
    std::cerr << "ikeer bench: " << e.what() << "\n";
    return cli::kExitConfigError;
  }
  fs::create_directories(work.path() / "logs");

  bench::BenchReport report;
  report.machine = bench::ReadMachineInfo();
  report.job_file = job.string();
  report.seconds = args.seconds;
  report.seed = args.seed;
  std::cout << std::fixed << std::setprecision(1);
  std::cout << "ikeer bench: job " << job.string() << ", work folder " << work.path().string()
            << (work.owned() ? " (temporary)" : "") << "\n"
            << std::flush;

  // 1. The corpora (child processes: see the file comment).
  std::vector<fs::path> corpora;
  for (int n : sizes) {
    const fs::path corpus = work.path() / ("corpus-" + std::to_string(n));
    const fs::path log = work.path() / "logs" / ("make-demo-corpus-" + std::to_string(n) + ".log");
    std::cout << "  corpus " << n << " x " << args.seconds << " s ... " << std::flush;
    const bench::ChildRun r =
        bench::RunChild({"make-demo-corpus", "--out", corpus.string(), "--sequences",
                         std::to_string(n), "--seconds", std::to_string(args.seconds), "--seed",
                         std::to_string(args.seed), "--defect-fraction", "0", "--force"},
                        log);
    if (r.exit_code != 0) {
      throw Error("bench: make-demo-corpus exited " + std::to_string(r.exit_code) + " (" +
                  log.string() + ")" + Tail(log, 5));
    }
    std::cout << r.wall_s << " s\n" << std::flush;
    corpora.push_back(corpus);
    bench::SizeResult size;
    size.sequences = n;
    size.frames = CorpusFrames(corpus);
    report.sizes.push_back(size);
  }

  // 2. The pipeline: `ikeer run` at 1 and 2 threads, fresh output folder each, and at 1 thread
  // without the feasibility terms when the job has them.
  const bool plain_ok = HasPlainTerms(job, work.path());
  for (size_t i = 0; i < sizes.size(); ++i) {
    for (int threads : {1, 2}) {
      const std::string tag = std::to_string(sizes[i]) + "-t" + std::to_string(threads);
      const fs::path out = work.path() / ("run-" + tag);
      const fs::path log = work.path() / "logs" / ("run-" + tag + ".log");
      fs::remove_all(out);
      std::cout << "  ikeer run, " << sizes[i] << " sequences, " << threads << " thread(s) ... "
                << std::flush;
      const bench::ChildRun r = bench::RunChild(
          {"run", job.string(), "--set", "corpus.path=" + corpora[i].string(), "--out",
           out.string(), "--threads", std::to_string(threads), "--progress", "none"},
          log);
      if (r.exit_code != cli::kExitOk && r.exit_code != cli::kExitSequencesFailed) {
        throw Error("bench: ikeer run exited " + std::to_string(r.exit_code) + " (" + log.string() +
                    ")" + Tail(log, 8));
      }
      std::cout << r.wall_s << " s, " << r.peak_rss_mb << " MiB"
                << (r.exit_code != 0 ? " (some sequences failed: see " + log.string() + ")" : "")
                << "\n"
                << std::flush;
      (threads == 1 ? report.sizes[i].pipeline_1 : report.sizes[i].pipeline_2) = r;
    }
    // The same pipeline, 1 thread, without the feasibility terms (bench_report.h), in this run
    // so that the ratio does not move with the machine.
    report.sizes[i].pipeline_1_plain.exit_code = -1;
    if (plain_ok) {
      const fs::path out = work.path() / ("run-" + std::to_string(sizes[i]) + "-plain");
      const fs::path log =
          work.path() / "logs" / ("run-" + std::to_string(sizes[i]) + "-plain.log");
      fs::remove_all(out);
      std::cout << "  ikeer run, " << sizes[i]
                << " sequences, 1 thread, without the feasibility terms ... " << std::flush;
      std::vector<std::string> argv = {
          "run",        job.string(), "--set",     "corpus.path=" + corpora[i].string(),
          "--out",      out.string(), "--threads", "1",
          "--progress", "none"};
      for (const std::string& o : bench::kPlainOverrides) {
        argv.push_back("--set");
        argv.push_back(o);
      }
      const bench::ChildRun r = bench::RunChild(argv, log);
      if (r.exit_code != cli::kExitOk && r.exit_code != cli::kExitSequencesFailed) {
        throw Error("bench: ikeer run exited " + std::to_string(r.exit_code) + " (" + log.string() +
                    ")" + Tail(log, 8));
      }
      std::cout << r.wall_s << " s\n" << std::flush;
      report.sizes[i].pipeline_1_plain = r;
    }
  }

  // 3. In-process stage timings and the KDL peer.
  for (size_t i = 0; i < sizes.size(); ++i) {
    std::cout << "  ik_init, ikeer_refine, KDL in-process, " << sizes[i] << " sequences ... "
              << std::flush;
    const Stopwatch watch;
    bench::StageBench stages(job.string(), corpora[i],
                             work.path() / ("stages-" + std::to_string(sizes[i])));
    report.sizes[i].stages = stages.Run();
    // The cost unit right after the stages it scales, in the same process and machine state.
    report.sizes[i].unit = stages.MeasureUnit();
    if (i == 0) {
      report.job_stages = stages.job_stages();
      report.refine_from_job = stages.refine_from_job();
      report.kdl_limbs = stages.kdl_limbs();
    }
    std::cout << watch.seconds() << " s\n" << std::flush;
  }

  std::cout << "\n" << bench::FormatBenchReport(report);
  if (!args.json.empty()) {
    io::WriteFileAtomically(args.json, bench::BenchReportJson(report).dump(2) + "\n");
    std::cout << "figures: " << args.json << "\n";
  }
  return cli::kExitOk;
}

cli::Action Setup(CLI::App* sub) {
  auto args = std::make_shared<Args>();
  sub->add_option("--sizes", args->sizes, "corpus sizes (sequences), comma-separated")
      ->capture_default_str();
  sub->add_option("--seconds", args->seconds, "motion length of every sequence (s, 6-600)")
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "demo corpus seed")->capture_default_str();
  sub->add_option("--job", args->job,
                  "job whose stage list is the pipeline (default: configs/demo.yaml)");
  sub->add_option("--json", args->json, "write the figures to this JSON file");
  sub->add_option("--work", args->work,
                  "work folder, kept afterwards (default: a temporary folder, removed)");
  return [args]() -> int { return RunBench(*args); };
}

}  // namespace

IKEER_COMMAND("bench",
              "Measure frames/s per core (ik_init, ikeer_refine, pipeline), thread scaling, "
              "peak memory, and orocos-KDL's IK as a peer",
              Setup);
