// Repeated mapping keys in YAML documents read from users (job files, robot descriptions,
// keypoint maps, capsule files, skeleton maps, evaluation files).
//
// YAML requires the keys of a mapping to be unique, but yaml-cpp accepts a repeated key and
// keeps both entries: `node["key"]` finds the first one while an iteration over the mapping
// sees both, so which value a reader uses depends on how it happens to read (the skeleton-map
// fuzzer found `pelvis:` given twice and one of them silently used; a robot.yaml with two
// `collision:` keys took the first). Every reader therefore refuses a document with a repeated
// key right after loading, naming the key's path and both lines.
#pragma once

#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>

namespace ikeer::io {

struct YamlRepeatedKey {
  std::string path;    // the key's path: "joints.pelvis", "stages[2].params.losses[0].weight"
  int line = 0;        // 1-based line of the second occurrence (0: the node has no mark)
  int first_line = 0;  // 1-based line of the first occurrence
};

// The first repeated scalar key of any mapping of `root`, in document order of the walk, or
// nullopt. Iterative (no stack overflow on deep nesting) and visits at most kMaxYamlNodes
// nodes (io/yaml_limits.h), so it is bounded even on an alias bomb; call it after
// YamlSizeProblem, which refuses those.
std::optional<YamlRepeatedKey> FindRepeatedYamlKey(const YAML::Node& root);

// "given twice (line 7; first on line 3); ...": the problem, for a caller to report with its
// file and the key's path; without "line 7" when the caller's message names that line itself.
std::string RepeatedKeyProblem(const YamlRepeatedKey& repeated, bool name_line = true);

}  // namespace ikeer::io
