// `ikeer view RUN_DIR [--sample KEY ...] [--meshes DIR] [--out FILE.html]`: one self-contained
// HTML page that plays a run's curated samples in a browser, offline (curation/view/view_page.h):
// the robot (the user's STL meshes or the project's capsules) posed by the project's FK, the
// scaled human beside or over it, the speech in sync, and a timeline of E_m / E_a, foot
// contacts, joint-limit proximity, self-collision depth and the cut-away ranges with reasons.
// Without --sample every sample of the manifest is embedded; with it, only those (the picker
// still lists the whole run).
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

#include "curation/core/diagnostics.h"
#include "curation/view/view_page.h"
#include "io/npy.h"
#include "tools/ikeer/command.h"
#include "tools/ikeer/view_builder.h"

namespace {

using namespace ikeer;
namespace fs = std::filesystem;

struct Args {
  std::string run;
  std::vector<std::string> samples;
  std::string meshes;
  std::string out;
  bool no_human = false;
};

int Run(const Args& args) {
  const auto start = std::chrono::steady_clock::now();
  cli::ViewBuildOptions options;
  options.run_dir = args.run;
  options.samples = args.samples;
  options.meshes = args.meshes;
  options.human = !args.no_human;
  const curation::view::ThreeJs three = curation::view::FindThreeJs();
  const curation::view::ViewRun run = cli::BuildViewRun(options);
  const fs::path out = args.out.empty() ? fs::path(args.run) / "view.html" : fs::path(args.out);
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  const std::string page = curation::view::RenderViewPage(run, three);
  io::WriteFileAtomically(out.string(), page);
  int embedded = 0;
  for (const curation::view::ViewSample& s : run.samples) {
    embedded += s.has_data;
    if (s.has_data && !s.human.missing.empty()) {
      std::cerr << "ikeer view: " << s.key << ": no human skeleton: " << s.human.missing << "\n";
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << "ikeer view: " << embedded << " of " << run.samples.size() << " sample(s) embedded, "
            << page.size() / 1024 << " KiB, " << seconds << " s\n";
  std::cout << out.string() << "\n";
  return cli::kExitOk;
}

cli::Action Setup(CLI::App* sub) {
  auto args = std::make_shared<Args>();
  sub->add_option("run", args->run, "output folder of a run (after `ikeer merge`)")->required();
  sub->add_option("--sample", args->samples,
                  "sample key to embed (repeatable; default: every sample of the run)");
  sub->add_option("--meshes", args->meshes,
                  "folder of STL meshes named after the URDF links (default: draw the robot's "
                  "collision capsules)");
  sub->add_option("--out,-o", args->out, "page to write (default: RUN/view.html)");
  sub->add_flag("--no-human", args->no_human, "do not rebuild the human source skeleton");
  return [args]() -> int {
    try {
      return Run(*args);
    } catch (const curation::ConfigError& e) {
      std::cerr << "ikeer view: " << e.what() << "\n";
      return cli::kExitConfigError;
    }
  };
}

}  // namespace

IKEER_COMMAND("view", "Write a self-contained HTML page that plays a run's samples", Setup);
