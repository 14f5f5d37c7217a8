// Acceptance of the filters (issue #5): on a demo corpus with injected defects, a real
// `ikeer run` of the filter stages — human_plausibility before retargeting, robot_attributes
// after ik_init + ikeer_refine — catches >= 95 % of the defective sequences with the right
// reason and drops <= 5 % of the clean ones (so the robot filter must keep clean motion). The truth
// is the generator's defects.json; the corpus is generated here from seed 20261212, chosen by the
// lead before any threshold was tuned and not to be changed to make this pass.
//
// Expected reason per defect kind (stage/reason; file-level kinds may be caught by `load`):
//   floating            human_plausibility/floating
//   ground_penetration  human_plausibility/ground_penetration
//   twisted_limb        human_plausibility/twisted_limb
//   nan_frames          human_plausibility/non_finite
//   root_teleport       human_plausibility/root_teleport
//   truncated_npz       load/unreadable_motion (a Fail: the file cannot be read)
//   missing_audio       human_plausibility/audio_missing, or load/audio_missing when load's
//                       missing_audio is `drop`
//   length_mismatch     human_plausibility/audio_no_overlap
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "common/run_fixture.h"
#include "common/test_util.h"

namespace ikeer::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kSeed = 20261212;
// 80 sequences of 10 s at defect fraction 0.5: 40 clean and 40 defective, 5 of each of the 8
// kinds, so one miss is 2.5 % of either group.
constexpr int kSequences = 80;
constexpr double kSeconds = 10.0;
constexpr double kDefectFraction = 0.5;

const std::map<std::string, std::set<std::string>>& AcceptedReasons() {
  static const std::map<std::string, std::set<std::string>> m = {
      {"floating", {"human_plausibility/floating"}},
      {"ground_penetration", {"human_plausibility/ground_penetration"}},
      {"twisted_limb", {"human_plausibility/twisted_limb"}},
      {"nan_frames", {"human_plausibility/non_finite"}},
      {"root_teleport", {"human_plausibility/root_teleport"}},
      {"truncated_npz", {"load/unreadable_motion"}},
      {"missing_audio", {"human_plausibility/audio_missing", "load/audio_missing"}},
      {"length_mismatch", {"human_plausibility/audio_no_overlap"}},
  };
  return m;
}

TEST(FilterAcceptance, CatchesDefectsWithTheRightReasonAndKeepsCleanSequences) {
  ScratchDir dir("filter_acceptance");
  const fs::path corpus = dir / "corpus";
  const CommandResult made =
      RunIkeer("make-demo-corpus --out " + corpus.string() + " --sequences " +
               std::to_string(kSequences) + " --seconds " + std::to_string(kSeconds) + " --seed " +
               std::to_string(kSeed) + " --defect-fraction " + std::to_string(kDefectFraction));
  ASSERT_EQ(made.exit_code, 0) << made.output;

  const fs::path job = dir / "job.yaml";
  WriteTextFile(job,
                "name: filter_acceptance\n"
                "corpus:\n  path: " +
                    corpus.string() + "\nrobot: " +
                    (SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml").string() +
                    "\nstages:\n"
                    "  - stage: load\n"
                    "  - stage: human_plausibility\n"
                    "  - stage: human_fk\n"
                    "  - stage: retarget_targets\n"
                    "  - stage: ik_init\n"
                    "  - stage: ikeer_refine\n"
                    "  - stage: robot_attributes\n"
                    "run:\n  progress: none\n");
  const fs::path out = dir / "out";
  const CommandResult run =
      RunIkeer("run " + job.string() + " --out " + out.string() + " --threads 2");
  // 3: some sequences failed (truncated_npz cannot be read); anything else is a broken run.
  ASSERT_TRUE(run.exit_code == 0 || run.exit_code == 3) << run.output;

  std::map<std::string, std::string> caught_as;  // id -> "stage/reason"
  for (const std::string& line : ReadLines(out / "rejected.jsonl")) {
    const json row = json::parse(line);
    caught_as[row["id"]] = row["stage"].get<std::string>() + "/" + row["reason"].get<std::string>();
  }
  const size_t kept = ReadLines(out / "manifest.jsonl").size();

  const json truth = json::parse(ReadTextFile(corpus / "defects.json"));
  ASSERT_EQ(truth["seed"].get<int>(), kSeed);
  std::map<std::string, std::map<std::string, int>> confusion;  // kind -> verdict -> count
  int defective = 0, right = 0, clean = 0, clean_dropped = 0;
  std::string misses;
  for (const json& d : truth["sequences"]) {
    const std::string id = d["id"], kind = d.value("defect", "clean");
    const auto it = caught_as.find(id);
    const std::string verdict = it == caught_as.end() ? "kept" : it->second;
    ++confusion[kind][verdict];
    if (kind == "clean") {
      ++clean;
      if (verdict != "kept") {
        ++clean_dropped;
        misses += "\n  clean " + id + " dropped as " + verdict;
      }
      continue;
    }
    ASSERT_EQ(AcceptedReasons().count(kind), 1u) << "unknown defect kind " << kind;
    ++defective;
    if (AcceptedReasons().at(kind).count(verdict)) {
      ++right;
    } else {
      misses += "\n  " + kind + " " + id + " (" + d.value("detail", "") + "): " + verdict;
    }
  }
  ASSERT_EQ(static_cast<size_t>(clean + defective), kept + caught_as.size());

  std::printf("confusion (defect kind -> verdict: count), seed %d, %d sequences:\n", kSeed,
              kSequences);
  for (const auto& [kind, verdicts] : confusion) {
    std::printf("  %-19s", kind.c_str());
    for (const auto& [verdict, n] : verdicts) std::printf("  %s: %d", verdict.c_str(), n);
    std::printf("\n");
  }
  const double caught = defective > 0 ? static_cast<double>(right) / defective : 0.0;
  const double false_drops = clean > 0 ? static_cast<double>(clean_dropped) / clean : 1.0;
  std::printf("defective caught with the right reason: %d / %d (%.1f %%)\n", right, defective,
              100.0 * caught);
  std::printf("clean dropped: %d / %d (%.1f %%)%s\n", clean_dropped, clean, 100.0 * false_drops,
              misses.c_str());

  EXPECT_GE(defective, 30);
  EXPECT_GE(clean, 30);
  EXPECT_EQ(confusion.size(), 9u) << "every defect kind and clean should occur";
  EXPECT_GE(caught, 0.95) << misses;
  EXPECT_LE(false_drops, 0.05) << misses;
}

}  // namespace
}  // namespace ikeer::testing
