// Shared scaffolding for end-to-end engine tests: a demo corpus made by `ikeer make-demo-corpus`,
// a job file that uses it with the test plug-in's stages, running `ikeer`, and reading back
// every sample of a run's shards.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/test_util.h"

namespace ikeer::testing {

// Makes (once per process and arguments) a demo corpus and returns its folder.
std::filesystem::path DemoCorpus(int sequences, double seconds, int seed);

// Writes a job file using `corpus`, the test plug-in and the given stage list (YAML, indented
// for the `stages:` key) into `dir`; returns its path.
std::filesystem::path WriteTestJob(const std::filesystem::path& dir,
                                   const std::filesystem::path& corpus,
                                   const std::string& stages_yaml,
                                   const std::string& extra_yaml = "");

// The default test stages: load, human_fk, synthetic_retarget, drop_by_id.
std::string DefaultTestStages(const std::string& drop_pattern = "", int delay_ms = 0);

// Runs `ikeer <args>`; `env` is prefixed to the command line (e.g. "IKEER_FAULT=x:1").
CommandResult RunIkeer(const std::string& args, const std::string& env = "");

// Every sample of every finished shard under OUT/shards: key -> (member name -> bytes).
// Fails the test (ADD_FAILURE) if a key appears twice.
using SampleSet = std::map<std::string, std::map<std::string, std::string>>;
SampleSet ReadAllSamples(const std::filesystem::path& out);

// Compares two sample sets and reports differing keys/members by name (not by dumping bytes).
::testing::AssertionResult SameSamples(const SampleSet& a, const SampleSet& b);

// Names of files under OUT/shards that are not finished shards (temporaries, partial files).
std::vector<std::string> NonShardFiles(const std::filesystem::path& out);

// Lines of a text file.
std::vector<std::string> ReadLines(const std::filesystem::path& path);

}  // namespace ikeer::testing
