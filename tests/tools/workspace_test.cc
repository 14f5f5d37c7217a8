// `ikeer workspace` run as a user runs it, on a tiny demo corpus. Oracles: octomap's own reader
// loads the .bt files; Python's xml.etree parses the picture and the report page (and counts the
// drawn targets); numpy reads the sequences' frame counts from the .npz files; the extreme
// tolerances (1 m: every target in reach; 0 m with a one-sample map: none) pin the fractions
// without trusting the code under test.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "common/run_fixture.h"
#include "common/test_util.h"
#include "io/beat2_corpus.h"

namespace ikeer {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using ::ikeer::testing::ReadTextFile;
using ::ikeer::testing::RunIkeer;
using ::ikeer::testing::RunPython;
using ::ikeer::testing::ScratchDir;
using ::ikeer::testing::WriteTextFile;
using ::testing::HasSubstr;
using ::testing::Not;

fs::path Corpus() { return testing::DemoCorpus(3, 6.0, 11); }

// Per effector and view: the number of drawn in-reach and outside targets, from the SVG.
const char* const kCountSvg = R"(
import json, sys, xml.etree.ElementTree as ET
ns = {'s': 'http://www.w3.org/2000/svg'}
root = ET.parse(sys.argv[1]).getroot()
out = {}
for eff in root.iter('{http://www.w3.org/2000/svg}g'):
    if eff.get('class') != 'ws-effector':
        continue
    views = {}
    for panel in eff.findall('s:g', ns):
        if panel.get('class') != 'ws-panel':
            continue
        counts = {}
        for g in panel.findall('s:g', ns):
            counts[g.get('class')] = len(g.findall('s:circle', ns)) + len(g.findall('s:rect', ns))
        views[panel.get('data-view')] = counts
    out[eff.get('data-point')] = views
print(json.dumps(out))
)";

// The report page: its section ids, and inside #workspace the table rows and whether an <svg>
// is embedded.
const char* const kReadReport = R"(
import json, sys, xml.etree.ElementTree as ET
text = open(sys.argv[1], encoding='utf-8').read()
text = text.replace('<!DOCTYPE html>', '')
root = ET.fromstring(text)
X = '{http://www.w3.org/1999/xhtml}'
def strip(t): return t.split('}')[-1]
sections = [e.get('id') for e in root.iter() if strip(e.tag) == 'section']
res = {'sections': sections, 'rows': {}, 'svg': False}
for e in root.iter():
    if strip(e.tag) == 'section' and e.get('id') == 'workspace':
        for sub in e.iter():
            if strip(sub.tag) == 'svg': res['svg'] = True
            if strip(sub.tag) == 'tr' and sub.get('data-keypoint'):
                res['rows'][sub.get('data-keypoint')] = [''.join(td.itertext()) for td in sub]
print(json.dumps(res))
)";

json RunJsonPython(const char* script, const std::string& args) {
  const testing::CommandResult r = RunPython(script, args);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  try {
    return json::parse(r.output);
  } catch (const std::exception& e) {
    ADD_FAILURE() << e.what() << "\n" << r.output;
    return json();
  }
}

std::string RunWorkspace(const fs::path& job, const fs::path& out, const std::string& extra = "") {
  const testing::CommandResult r =
      RunIkeer("workspace " + job.string() + " --out " + out.string() + " " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return r.output;
}

TEST(WorkspaceTest, WritesMapsPictureNumbersAndTheReportSection) {
  ScratchDir scratch("workspace");
  const fs::path job =
      testing::WriteTestJob(scratch.path(), Corpus(), testing::DefaultTestStages());
  const fs::path out = scratch / "out";
  const testing::CommandResult run = RunIkeer("run " + job.string() + " --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(ReadTextFile(out / "report.html"), Not(HasSubstr("id=\"workspace\"")));

  const std::string log = RunWorkspace(job, out, "--sequences 2");
  std::printf("%s", log.c_str());
  EXPECT_THAT(log, HasSubstr("reachability maps: built into"));
  const fs::path dir = out / "workspace";
  const json w = json::parse(ReadTextFile(dir / "workspace.json"));

  // Frames: every frame of the sequences used, as numpy counts them, minus the non-finite ones.
  ASSERT_TRUE(w["sequences"].is_array());
  ASSERT_GE(w["sequences"].size(), 1u);
  EXPECT_LE(w["sequences"].size(), 2u);
  const io::Beat2Corpus corpus = io::Beat2Corpus::Open(Corpus().string());
  std::string paths;
  for (const json& id : w["sequences"]) {
    for (const io::SequenceRef& ref : corpus.sequences()) {
      if (ref.id == id.get<std::string>()) paths += " " + ref.motion_path;
    }
  }
  const testing::CommandResult np = RunPython(
      "import sys, numpy as np\nprint(sum(np.load(p)['poses'].shape[0] for p in sys.argv[1:]))\n",
      paths);
  ASSERT_EQ(np.exit_code, 0) << np.output;
  const int64_t frames = w["frames"].get<int64_t>();
  EXPECT_EQ(frames + w["non_finite_frames"].get<int64_t>(), std::stoll(np.output));
  EXPECT_GT(frames, 0);

  // The maps: octomap reads them back; numbers in range; the SVG draws exactly the counted
  // targets (the corpus is small enough for every point to be drawn).
  const json svg = RunJsonPython(kCountSvg, (dir / "workspace.svg").string());
  ASSERT_EQ(w["effectors"].size(), 2u);
  for (const json& e : w["effectors"]) {
    const std::string point = e["point"].get<std::string>();
    octomap::OcTree tree(0.1);
    ASSERT_TRUE(tree.readBinary((dir / e["bt"].get<std::string>()).string())) << point;
    EXPECT_DOUBLE_EQ(tree.getResolution(), w["options"]["resolution_m"].get<double>());
    EXPECT_EQ(tree.getNumLeafNodes(), e["leaves"].get<size_t>());
    EXPECT_GT(tree.getNumLeafNodes(), 1000u);
    const double f = e["fraction_outside"].get<double>();
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
    EXPECT_EQ(e["frames"], frames);
    const int64_t outside = e["outside"].get<int64_t>();
    EXPECT_NEAR(f, static_cast<double>(outside) / frames, 1e-12);
    for (const char* view : {"sagittal", "frontal"}) {
      const json& c = svg[point][view];
      EXPECT_EQ(c["ws-out"], outside) << point << " " << view;
      EXPECT_EQ(c["ws-in"], frames - outside) << point << " " << view;
      EXPECT_GT(c["ws-reach"].get<int>(), 10) << point << " " << view;
    }
  }
  const double any = w["fraction_any_outside"].get<double>();
  EXPECT_GE(any, 0.0);
  EXPECT_LE(any, 1.0);
  EXPECT_GE(any + 1e-12, std::max(w["effectors"][0]["fraction_outside"].get<double>(),
                                  w["effectors"][1]["fraction_outside"].get<double>()));
  EXPECT_TRUE(
      fs::exists(out / "cache/reachability" / w["cache_key"].get<std::string>() / "manifest.json"));

  // Again: loaded from the cache, the same bytes everywhere.
  const std::string svg_bytes = ReadTextFile(dir / "workspace.svg");
  const std::string json_bytes = ReadTextFile(dir / "workspace.json");
  const std::string bt_bytes = ReadTextFile(dir / w["effectors"][0]["bt"].get<std::string>());
  EXPECT_THAT(RunWorkspace(job, out, "--sequences 2"), HasSubstr("reachability maps: loaded from"));
  EXPECT_EQ(ReadTextFile(dir / "workspace.svg"), svg_bytes);
  EXPECT_EQ(ReadTextFile(dir / "workspace.json"), json_bytes);
  EXPECT_EQ(ReadTextFile(dir / w["effectors"][0]["bt"].get<std::string>()), bt_bytes);

  // The report: a Workspace section with the picture inline and the numbers of the json.
  const testing::CommandResult report = RunIkeer("report " + out.string());
  ASSERT_EQ(report.exit_code, 0) << report.output;
  const json page = RunJsonPython(kReadReport, (out / "report.html").string());
  EXPECT_THAT(page["sections"].get<std::vector<std::string>>(), ::testing::Contains("workspace"));
  EXPECT_TRUE(page["svg"].get<bool>());
  for (const json& e : w["effectors"]) {
    const json& row = page["rows"][e["keypoint"].get<std::string>()];
    ASSERT_EQ(row.size(), 5u) << page.dump();
    EXPECT_EQ(row[2], std::to_string(frames));
    EXPECT_EQ(row[3], std::to_string(e["outside"].get<int64_t>()));
  }
  EXPECT_THAT(ReadTextFile(out / "report.html"), Not(HasSubstr("src=")));

  // A damaged workspace.json stops the report with its name.
  WriteTextFile(dir / "workspace.json", "[1, 2]");
  const testing::CommandResult bad = RunIkeer("report " + out.string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.output, HasSubstr("workspace.json"));
}

// The reach settings come from the job's robot_attributes stage (so the command shares the
// stage's cache): a 0.5 m tolerance puts every target in reach, a one-sample map with no
// tolerance none.
TEST(WorkspaceTest, ExtremeTolerancesGiveNoneAndAllOutside) {
  ScratchDir scratch("workspace_tol");
  for (const auto& [params, expected] : std::vector<std::pair<std::string, double>>{
           {"{reach_samples: 2000, reach_resolution_m: 0.05, reach_tolerance_m: 0.5}", 0.0},
           {"{reach_samples: 1, reach_tolerance_m: 0.0}", 1.0}}) {
    const fs::path job = testing::WriteTestJob(
        scratch.path(), Corpus(),
        testing::DefaultTestStages() +
            "  - stage: retarget_targets\n    needs: [synthetic_retarget]\n"
            "  - stage: robot_attributes\n    needs: [retarget_targets]\n    params: " +
            params + "\n");
    const fs::path out = scratch / ("out" + std::to_string(static_cast<int>(expected)));
    RunWorkspace(job, out, "--sequences 1");
    const json w = json::parse(ReadTextFile(out / "workspace/workspace.json"));
    ASSERT_GT(w["frames"].get<int64_t>(), 0);
    for (const json& e : w["effectors"]) {
      EXPECT_EQ(e["fraction_outside"].get<double>(), expected) << params;
    }
    EXPECT_EQ(w["fraction_any_outside"].get<double>(), expected);
  }
}

TEST(WorkspaceTest, AJobWithoutARobotIsAConfigError) {
  ScratchDir scratch("workspace_norobot");
  const fs::path job = scratch / "job.yaml";
  WriteTextFile(
      job, "name: x\ncorpus:\n  path: " + Corpus().string() +
               "\nstages:\n  - stage: load\noutput:\n  dir: " + (scratch / "out").string() + "\n");
  const testing::CommandResult r = RunIkeer("workspace " + job.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("robot"));
  EXPECT_FALSE(fs::exists(scratch / "out/workspace"));
}

// A job whose refinement uses a plug-in's loss opens in `ikeer workspace` exactly as in
// `ikeer run` (one OpenJob: the plug-in's losses are there when ikeer_refine is validated).
TEST(WorkspaceTest, AJobWithAPluginLossWorks) {
  ScratchDir scratch("workspace_plugin");
  const fs::path job = scratch / "job.yaml";
  WriteTextFile(job,
                "name: plug\ncorpus: {path: " + Corpus().string() + "}\nrobot: " +
                    (testing::SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml").string() +
                    "\nplugins: [" IKEER_EXAMPLE_LOSS_PLUGIN
                    "]\nstages:\n"
                    "  - stage: load\n  - stage: human_fk\n  - stage: retarget_targets\n"
                    "  - stage: ik_init\n  - stage: ikeer_refine\n    params:\n"
                    "      losses:\n        - {loss: keypoints, weight: 1}\n"
                    "        - {loss: pelvis_height, weight: 10, params: {z_m: 0.7}}\n"
                    "  - stage: robot_attributes\n    params: {reach_samples: 2000}\n");
  RunWorkspace(job, scratch / "out", "--sequences 1");
  const json w = json::parse(ReadTextFile(scratch / "out/workspace/workspace.json"));
  EXPECT_GT(w["frames"].get<int64_t>(), 0) << w.dump();
  // Without the plug-in the same job is refused before any work, naming the loss.
  WriteTextFile(scratch / "noplug.yaml", [&] {
    std::string text = ReadTextFile(job);
    const std::string from = "plugins: [" IKEER_EXAMPLE_LOSS_PLUGIN "]\n";
    text.replace(text.find(from), from.size(), "");
    return text;
  }());
  const testing::CommandResult r = RunIkeer("workspace " + (scratch / "noplug.yaml").string() +
                                            " --out " + (scratch / "out2").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("unknown loss 'pelvis_height'"));
}

}  // namespace
}  // namespace ikeer
