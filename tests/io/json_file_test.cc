// io/json_file: values read back as written, and every error names where it is — the file,
// the line of a JSON Lines file (blank lines counted, as the listings' readers always did) and
// the byte nlohmann stopped at (positions derived by hand from the fixtures' text).
#include "io/json_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"

namespace ikeer::io {
namespace {

using ikeer::testing::ScratchDir;
using ikeer::testing::WriteTextFile;
using nlohmann::json;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
namespace fs = std::filesystem;

TEST(JsonFileTest, ReadsAFileWhole) {
  ScratchDir dir("json-file");
  const fs::path path = dir / "stats.json";
  WriteTextFile(path, "{\n  \"kept\": 3,\n  \"ids\": [\"a\", \"b\"],\n  \"x\": 0.25\n}\n");
  const json j = ReadJsonFile(path);
  EXPECT_EQ(j, json({{"kept", 3}, {"ids", {"a", "b"}}, {"x", 0.25}}));
}

TEST(JsonFileTest, MalformedFileNamesTheFileAndTheByte) {
  ScratchDir dir("json-file");
  const fs::path path = dir / "run.json";
  // The second comma is the 9th byte: {"a": 1,,
  WriteTextFile(path, "{\"a\": 1,, \"b\": 2}");
  // nlohmann's own message follows the position.
  EXPECT_THAT([&] { ReadJsonFile(path); },
              ThrowsMessage<Error>(AllOf(HasSubstr(path.string() + ": malformed JSON at byte 9: "),
                                         HasSubstr("syntax error"))));

  // Cut short: parsing stops at the end of the 7 bytes.
  WriteTextFile(path, "{\"a\": ");
  EXPECT_THAT([&] { ReadJsonFile(path); },
              ThrowsMessage<Error>(HasSubstr(path.string() + ": malformed JSON at byte 7: ")));
  // Empty, and a second value after the first: both malformed, not a silent null or prefix.
  WriteTextFile(path, "");
  EXPECT_THAT([&] { ReadJsonFile(path); },
              ThrowsMessage<Error>(HasSubstr(path.string() + ": malformed JSON")));
  WriteTextFile(path, "{} {}");
  EXPECT_THAT([&] { ReadJsonFile(path); },
              ThrowsMessage<Error>(HasSubstr(path.string() + ": malformed JSON at byte 4: ")));
}

TEST(JsonFileTest, UnreadableFileNamesTheFileAndWhy) {
  ScratchDir dir("json-file");
  EXPECT_THAT([&] { ReadJsonFile(dir / "absent.json"); },
              ThrowsMessage<Error>((dir / "absent.json").string() +
                                   ": cannot open: No such file or directory"));
  EXPECT_THAT([&] { ReadJsonLines(dir / "absent.jsonl"); },
              ThrowsMessage<Error>((dir / "absent.jsonl").string() +
                                   ": cannot open: No such file or directory"));
  fs::create_directories(dir / "folder.json");
  EXPECT_THAT(
      [&] { ReadJsonFile(dir / "folder.json"); },
      ThrowsMessage<Error>((dir / "folder.json").string() + ": cannot open: it is a folder"));
}

TEST(JsonFileTest, JsonLinesSkipBlankLinesButCountThem) {
  ScratchDir dir("json-file");
  const fs::path path = dir / "manifest.jsonl";
  // Line 1 ends in CRLF; 2 is empty, 3 only spaces and a tab; 4 and 5 values, no final newline.
  WriteTextFile(path, "{\"id\": \"a\"}\r\n\n  \t\n[1, 2]\n\"last\"");
  const std::vector<JsonLine> rows = ReadJsonLines(path);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].value, json({{"id", "a"}}));
  EXPECT_EQ(rows[0].where, path.string() + ":1");
  EXPECT_EQ(rows[1].value, json({1, 2}));
  EXPECT_EQ(rows[1].where, path.string() + ":4");
  EXPECT_EQ(rows[2].value, json("last"));
  EXPECT_EQ(rows[2].where, path.string() + ":5");

  WriteTextFile(path, "");
  EXPECT_TRUE(ReadJsonLines(path).empty());
  WriteTextFile(path, "\n\r\n \n");
  EXPECT_TRUE(ReadJsonLines(path).empty());
}

TEST(JsonFileTest, MalformedJsonLineNamesFileLineAndByte) {
  ScratchDir dir("json-file");
  const fs::path path = dir / "rejected.jsonl";
  // Line 3 (after a blank line 2) is cut short after its 13 bytes.
  WriteTextFile(path, "{\"id\": \"r01\"}\n\n{\"id\": \"r02\"\n{\"id\": \"r03\"}\n");
  EXPECT_THAT(
      [&] { ReadJsonLines(path); },
      ThrowsMessage<Error>(HasSubstr(path.string() + ":3: malformed JSON line at byte 13: ")));
  // Two values on one line are one malformed line, not two rows.
  WriteTextFile(path, "{} {}\n");
  EXPECT_THAT(
      [&] { ReadJsonLines(path); },
      ThrowsMessage<Error>(HasSubstr(path.string() + ":1: malformed JSON line at byte 4: ")));
}

TEST(JsonFileTest, ParseJsonNamesItsContext) {
  EXPECT_EQ(ParseJson("{\"fps\": 30}", "shard.tar: sample k.json"), json({{"fps", 30}}));
  EXPECT_THAT(
      [] { ParseJson("{\"fps\": }", "shard.tar: sample k.json"); },
      ThrowsMessage<Error>(HasSubstr("shard.tar: sample k.json: malformed JSON at byte 9: ")));
}

}  // namespace
}  // namespace ikeer::io
