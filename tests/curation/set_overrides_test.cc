// `--set` on the shipped demo job with the built-in stages and losses: a loss of the
// refinement's list is addressed by its name as well as by its index (the bench switches the
// feasibility terms off this way), both reach the same element (same config hash), and a name
// the list does not hold is a config error naming it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/test_util.h"
#include "curation/builtins/builtin_stages.h"
#include "curation/job_config.h"
#include "curation/open_job.h"

namespace ikeer {
namespace {

using ::testing::HasSubstr;

std::string Hash(const std::vector<std::string>& sets) {
  static const testing::ScratchDir dir("set-overrides");  // one corpus path for every hash
  std::vector<std::string> all = {"corpus.path=" + dir.path().string()};
  all.insert(all.end(), sets.begin(), sets.end());
  const curation::JobRegistries reg = curation::BuiltinRegistries();
  return curation::LoadJobConfig((testing::SourceDir() / "configs/demo.yaml").string(), all,
                                 reg.stages, reg.extensions.get())
      .Hash();
}

TEST(SetOverrides, LossesAreAddressedByNameOrIndex) {
  const std::string base = Hash({});
  const std::string by_name = Hash({"stages.ikeer_refine.params.losses.self_collision.weight=0"});
  const std::string by_index = Hash({"stages.ikeer_refine.params.losses.7.weight=0"});
  EXPECT_NE(by_name, base);
  EXPECT_EQ(by_name, by_index);
  EXPECT_NE(Hash({"stages.ikeer_refine.params.losses.foot_contact.params.swing_clearance_m=0"}),
            base);
  try {
    Hash({"stages.ikeer_refine.params.losses.nosuch.weight=0"});
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const curation::ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no element 'nosuch' in stages.ikeer_refine.params.losses"));
  }
  try {
    Hash({"stages.ikeer_refine.params.losses.foot_contact.params.swing_clearance_m=1"});
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const curation::ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("swing_clearance_m"));
  }
}

}  // namespace
}  // namespace ikeer
