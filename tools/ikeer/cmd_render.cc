// `ikeer render RUN_DIR --sample KEY --out FILE.mp4 [--meshes DIR] [--width W --height H]`:
// a video of one sample for slides and papers — the viewer page (`ikeer view`) in its render
// layout (robot, human, timeline), stepped frame by frame in headless Chromium
// (headless_chromium.h), one screenshot per motion frame, encoded by ffmpeg (H.264 at the
// sample's frame rate) with the sample's speech muxed in (AAC). The video has exactly the
// sample's frames (one image each; no -frames:v, which would also stop the audio early) and the
// audio is the shard's <key>.audio.wav, as long as the sample.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "curation/core/diagnostics.h"
#include "curation/view/view_page.h"
#include "io/error.h"
#include "io/npy.h"
#include "tools/ikeer/command.h"
#include "tools/ikeer/headless_chromium.h"
#include "tools/ikeer/view_builder.h"

namespace {

using namespace ikeer;
namespace fs = std::filesystem;

struct Args {
  std::string run;
  std::string sample;
  std::string meshes;
  std::string out;
  int width = 1280;
  int height = 720;
  bool no_human = false;
};

// Runs argv[0] with argv (no shell); throws Error with the command when it fails.
void RunProgram(const std::vector<std::string>& argv) {
  const pid_t pid = fork();
  if (pid < 0) throw Error("fork() failed");
  if (pid == 0) {
    std::vector<char*> a;
    for (const std::string& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    execvp(a[0], a.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string cmd;
    for (const std::string& s : argv) cmd += (cmd.empty() ? "" : " ") + s;
    throw Error("`" + cmd + "` failed (exit " +
                std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  }
}

// A temporary folder removed when the command ends, however it ends.
struct TempDir {
  fs::path path;
  TempDir() {
    char tmpl[] = "/tmp/ikeer-render-XXXXXX";
    if (mkdtemp(tmpl) == nullptr) throw Error("cannot create a temporary folder in /tmp");
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string FrameRate(double fps) {
  if (std::abs(fps - std::round(fps)) < 1e-9) return std::to_string(std::lround(fps));
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9g", fps);
  return buf;
}

int Run(const Args& args) {
  const auto start = std::chrono::steady_clock::now();
  cli::ViewBuildOptions options;
  options.run_dir = args.run;
  options.samples = {args.sample};
  options.meshes = args.meshes;
  options.human = !args.no_human;
  const curation::view::ThreeJs three = curation::view::FindThreeJs();
  const std::string chromium = cli::HeadlessChromium::FindBinary();
  curation::view::ViewRun run = cli::BuildViewRun(options);
  const curation::view::ViewSample& sample = run.samples.at(static_cast<size_t>(run.initial));
  // Only the rendered sample's data goes into the page (the picker is hidden anyway).
  TempDir tmp;
  const fs::path page = tmp.path / "view.html";
  io::WriteFileAtomically(page.string(), curation::view::RenderViewPage(run, three));
  const fs::path audio = tmp.path / "audio.wav";
  if (!sample.audio_wav.empty()) io::WriteFileAtomically(audio.string(), sample.audio_wav);
  fs::create_directories(tmp.path / "frames");

  {
    cli::HeadlessChromium browser(chromium, args.width, args.height);
    browser.Navigate("file://" + page.string() + "#layout=render&sample=" + sample.key);
    browser.WaitFor("window.ikeerView && ikeerView.ready", 60.0);
    const nlohmann::json errors = browser.Evaluate("ikeerView.errors");
    if (!errors.empty()) throw Error("the viewer page reported errors: " + errors.dump());
    for (int t = 0; t < sample.frames; ++t) {
      browser.Evaluate("ikeerView.setFrame(" + std::to_string(t) + ")");
      char name[32];
      std::snprintf(name, sizeof(name), "frame_%06d.png", t);
      io::WriteFileAtomically((tmp.path / "frames" / name).string(), browser.Screenshot());
    }
  }
  const fs::path out = args.out;
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  std::vector<std::string> ffmpeg = {
      "ffmpeg",     "-y",
      "-loglevel",  "error",
      "-framerate", FrameRate(sample.fps),
      "-i",         (tmp.path / "frames" / "frame_%06d.png").string()};
  if (!sample.audio_wav.empty()) {
    ffmpeg.insert(ffmpeg.end(), {"-i", audio.string(), "-map", "0:v", "-map", "1:a", "-c:a", "aac",
                                 "-b:a", "128k"});
  }
  ffmpeg.insert(ffmpeg.end(),
                {"-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "20", "-vf",
                 "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-movflags", "+faststart", out.string()});
  RunProgram(ffmpeg);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << "ikeer render: " << sample.key << ": " << sample.frames << " frames at "
            << sample.fps << " fps" << (sample.audio_wav.empty() ? " (no audio)" : " + speech")
            << ", " << seconds << " s\n";
  std::cout << out.string() << "\n";
  return cli::kExitOk;
}

cli::Action Setup(CLI::App* sub) {
  auto args = std::make_shared<Args>();
  sub->add_option("run", args->run, "output folder of a run (after `ikeer merge`)")->required();
  sub->add_option("--sample", args->sample, "sample key to render")->required();
  sub->add_option("--out,-o", args->out, "video to write (.mp4)")->required();
  sub->add_option("--meshes", args->meshes, "folder of STL meshes named after the URDF links");
  sub->add_option("--width", args->width, "video width (px)")
      ->check(CLI::Range(160, 3840))
      ->capture_default_str();
  sub->add_option("--height", args->height, "video height (px)")
      ->check(CLI::Range(120, 2160))
      ->capture_default_str();
  sub->add_flag("--no-human", args->no_human, "do not draw the human source skeleton");
  return [args]() -> int {
    try {
      return Run(*args);
    } catch (const curation::ConfigError& e) {
      std::cerr << "ikeer render: " << e.what() << "\n";
      return cli::kExitConfigError;
    }
  };
}

}  // namespace

IKEER_COMMAND("render", "Render one sample of a run to an mp4 video with its speech", Setup);
