#include "common/stage_harness.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>

#include "common/test_util.h"
#include "curation/builtins/builtin_stages.h"
#include "curation/core/diagnostics.h"
#include "io/beat2_corpus.h"
#include "retarget/retarget_setup.h"
#include "retarget/robot_description.h"

namespace ikeer::testing {

StageHarness::StageHarness() {
  curation::JobRegistries r = curation::BuiltinRegistries();
  registry_ = r.stages;
  resources_.extensions = r.extensions;
  resources_.config_dir = (SourceDir() / "configs").string();
  auto robot = std::make_shared<retarget::RobotDescription>(
      retarget::LoadRobotDescription(SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml"));
  resources_.robot = robot;
  auto setup = std::make_shared<retarget::RetargetSetup>();
  setup->keypoint_map_file = (SourceDir() / "configs/keypoint_maps/g1_smplx.yaml").string();
  setup->map = retarget::KeypointMap::Load(setup->keypoint_map_file, *robot);
  resources_.retarget = setup;
}

std::unique_ptr<curation::Stage> StageHarness::Make(
    const std::string& name, const std::vector<std::string>& overrides) const {
  const curation::StageInfo* info = registry_.Find(name);
  if (info == nullptr) throw Error("no stage " + name);
  curation::Params p = curation::DefaultParams(info->params);
  if (!overrides.empty()) {
    YAML::Node n;
    for (const std::string& o : overrides) {
      const size_t eq = o.find('=');
      n[o.substr(0, eq)] = YAML::Load(o.substr(eq + 1));
    }
    curation::Diagnostics d;
    p = curation::ResolveParams(info->params, n, name, &d);
    d.ThrowIfAny();
  }
  return info->create(p, resources_);
}

std::string StageHarness::CleanSequenceId(const std::filesystem::path& corpus) {
  const auto defects = nlohmann::json::parse(ReadTextFile(corpus / "defects.json"));
  for (const auto& d : defects["sequences"]) {
    if (d.value("defect", "clean") == "clean") return d["id"].get<std::string>();
  }
  return "";
}

curation::Sequence StageHarness::CleanSequence(const std::filesystem::path& corpus,
                                               const std::vector<std::string>& stages) const {
  curation::Sequence seq;
  const std::string clean = CleanSequenceId(corpus);
  const io::Beat2Corpus listing = io::Beat2Corpus::Open(corpus.string());
  for (const auto& ref : listing.sequences()) {
    if (ref.id == clean) seq.ref = ref;
  }
  EXPECT_FALSE(seq.ref.id.empty()) << "no clean sequence in " << corpus;
  for (const std::string& name : stages) {
    const curation::StageResult r = Make(name)->Process(seq);
    EXPECT_EQ(r.decision, curation::Decision::kKeep) << name << ": " << r.details;
  }
  return seq;
}

curation::Metrics StageHarness::Measure(curation::Sequence seq) const {
  const curation::StageResult r = Make("retarget_metrics")->Process(seq);
  EXPECT_EQ(r.decision, curation::Decision::kKeep) << r.details;
  return r.metrics;
}

}  // namespace ikeer::testing
