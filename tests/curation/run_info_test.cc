// curation/run_info: run.json's bytes (a hand-written expected file: keys by name, two-space
// indent, final newline), the round trip, the write-once / refuse-to-resume rule with the
// changed key named, and errors naming the file and the missing or wrong member.
#include "curation/run_info.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "common/test_util.h"
#include "curation/core/diagnostics.h"
#include "io/error.h"

namespace ikeer::curation {
namespace {

using ikeer::testing::ReadTextFile;
using ikeer::testing::ScratchDir;
using ikeer::testing::WriteTextFile;
using nlohmann::json;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::ThrowsMessage;
namespace fs = std::filesystem;

RunInfo Sample() {
  RunInfo info;
  info.ikeer_version = "0.1.0";
  info.config_hash = "c0ffee";
  info.robot_hash = "feed";
  info.num_tasks = 2;
  info.job_file = "/jobs/demo.yaml";
  info.job_name = "demo";
  info.config = {{"stages", {{{"id", "ik"}, {"params", {{"iters", 5}}}}}}, {"corpus", "beat2"}};
  return info;
}

TEST(RunInfoTest, WritesRunJsonOnceWithTheseBytes) {
  ScratchDir dir("run-info");
  const RunLayout layout{dir.path()};
  EXPECT_FALSE(IsRunFolder(layout));
  CheckOrWriteRunInfo(layout, Sample(), /*restart=*/false);
  EXPECT_TRUE(IsRunFolder(layout));
  EXPECT_EQ(ReadTextFile(layout.run_json()), R"({
  "config": {
    "corpus": "beat2",
    "stages": [
      {
        "id": "ik",
        "params": {
          "iters": 5
        }
      }
    ]
  },
  "config_hash": "c0ffee",
  "ikeer_version": "0.1.0",
  "job_file": "/jobs/demo.yaml",
  "job_name": "demo",
  "num_tasks": 2,
  "robot_hash": "feed"
}
)");
}

TEST(RunInfoTest, RoundTrip) {
  ScratchDir dir("run-info");
  const RunLayout layout{dir.path()};
  RunInfo info = Sample();
  info.config["trim"] = {{"policy", "trim"}};
  CheckOrWriteRunInfo(layout, info, false);
  const RunInfo back = ReadRunInfo(layout);
  EXPECT_EQ(back.ikeer_version, info.ikeer_version);
  EXPECT_EQ(back.config_hash, info.config_hash);
  EXPECT_EQ(back.robot_hash, info.robot_hash);
  EXPECT_EQ(back.num_tasks, info.num_tasks);
  EXPECT_EQ(back.job_file, info.job_file);
  EXPECT_EQ(back.job_name, info.job_name);
  EXPECT_EQ(back.config, info.config);
  EXPECT_TRUE(back.UsesTrimPolicy());
  EXPECT_FALSE(Sample().UsesTrimPolicy());
  EXPECT_EQ(ToJson(RunInfoFromJson(ToJson(info), "x")), ToJson(info));
}

TEST(RunInfoTest, SameRunResumesAndLeavesTheFileAlone) {
  ScratchDir dir("run-info");
  const RunLayout layout{dir.path()};
  CheckOrWriteRunInfo(layout, Sample(), false);
  // A later task's start may differ only in what run.json does not check: not overwritten.
  RunInfo later = Sample();
  later.job_file = "/elsewhere/demo.yaml";
  CheckOrWriteRunInfo(layout, later, false);
  EXPECT_EQ(ReadRunInfo(layout).job_file, "/jobs/demo.yaml");
}

TEST(RunInfoTest, IncompatibleStartNamesTheChangedKeys) {
  ScratchDir dir("run-info");
  const RunLayout layout{dir.path()};
  CheckOrWriteRunInfo(layout, Sample(), false);
  const std::string before = ReadTextFile(layout.run_json());

  RunInfo changed = Sample();
  changed.config_hash = "beef";
  changed.config["stages"][0]["params"]["iters"] = 7;
  changed.config["output"] = {{"reports", false}};
  changed.config.erase("corpus");
  std::string e;
  try {
    CheckOrWriteRunInfo(layout, changed, false);
  } catch (const ConfigError& error) {
    e = error.what();
  }
  EXPECT_THAT(e, HasSubstr(layout.run_json().string()));
  EXPECT_THAT(e, HasSubstr("refusing to resume"));
  EXPECT_THAT(e, HasSubstr("config_hash: \"c0ffee\" -> \"beef\""));
  EXPECT_THAT(e, Not(HasSubstr("num_tasks:")));
  EXPECT_THAT(e, HasSubstr("stages[0].params.iters: 5 -> 7"));
  EXPECT_THAT(e, HasSubstr("output.reports: (absent) -> false"));
  EXPECT_THAT(e, HasSubstr("corpus: \"beat2\" -> (absent)"));
  EXPECT_EQ(ReadTextFile(layout.run_json()), before);

  RunInfo tasks = Sample();
  tasks.num_tasks = 3;
  EXPECT_THAT([&] { CheckOrWriteRunInfo(layout, tasks, false); },
              ThrowsMessage<Error>(HasSubstr("num_tasks: 2 -> 3")));
  RunInfo robot = Sample();
  robot.robot_hash = "d00d";
  EXPECT_THAT([&] { CheckOrWriteRunInfo(layout, robot, false); },
              ThrowsMessage<Error>(HasSubstr("robot_hash: \"feed\" -> \"d00d\"")));

  // --restart starts the folder over with the new settings.
  CheckOrWriteRunInfo(layout, tasks, /*restart=*/true);
  EXPECT_EQ(ReadRunInfo(layout).num_tasks, 3);
}

TEST(RunInfoTest, BadRunJsonNamesTheFileAndTheMember) {
  ScratchDir dir("run-info");
  const RunLayout layout{dir.path()};
  EXPECT_THAT([&] { ReadRunInfo(layout); },
              ThrowsMessage<Error>(dir.path().string() + ": not a run folder (no run.json)"));

  const std::string path = layout.run_json().string();
  json j = ToJson(Sample());
  j.erase("robot_hash");
  WriteTextFile(layout.run_json(), j.dump());
  EXPECT_THAT([&] { ReadRunInfo(layout); },
              ThrowsMessage<Error>(HasSubstr(path + ": no \"robot_hash\"")));

  j = ToJson(Sample());
  j["num_tasks"] = "2";
  WriteTextFile(layout.run_json(), j.dump());
  EXPECT_THAT([&] { ReadRunInfo(layout); },
              ThrowsMessage<Error>(HasSubstr(path + ": \"num_tasks\" is not")));
  j["num_tasks"] = 0;
  WriteTextFile(layout.run_json(), j.dump());
  EXPECT_THAT([&] { ReadRunInfo(layout); },
              ThrowsMessage<Error>(HasSubstr(path + ": \"num_tasks\" is not")));

  j = ToJson(Sample());
  j["config"] = json::array();
  WriteTextFile(layout.run_json(), j.dump());
  EXPECT_THAT([&] { ReadRunInfo(layout); },
              ThrowsMessage<Error>(HasSubstr(path + ": \"config\" is not an object")));

  WriteTextFile(layout.run_json(), "[1, 2]");
  EXPECT_THAT([&] { ReadRunInfo(layout); },
              ThrowsMessage<Error>(HasSubstr(path + ": expected a JSON object")));

  // Malformed: the reader's error; a start is refused with the way out.
  WriteTextFile(layout.run_json(), "{\"config_hash\": ");
  EXPECT_THAT([&] { ReadRunInfo(layout); },
              ThrowsMessage<Error>(HasSubstr(path + ": malformed JSON at byte")));
  EXPECT_THAT([&] { CheckOrWriteRunInfo(layout, Sample(), false); },
              ThrowsMessage<Error>(
                  AllOf(HasSubstr(path + ": malformed JSON"), HasSubstr("use --restart"))));
}

}  // namespace
}  // namespace ikeer::curation
