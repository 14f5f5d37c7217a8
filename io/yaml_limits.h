// A bound on the size of YAML documents read from users (job files, robot descriptions, keypoint
// maps, capsules, evaluation files).
//
// YAML anchors and aliases let a few hundred bytes describe a tree of 10^9 nodes (the "billion
// laughs" bomb: each level a list of ten aliases of the level below). yaml-cpp shares aliased
// nodes, so loading such a document is cheap — but everything that walks or emits the tree
// expands it: the validators, and YAML::Emitter (a MapList parameter such as ikeer_refine's
// `losses` is stored as flow YAML text), which would build a 10^9-element string. Every reader
// therefore counts the tree as if expanded right after loading and refuses it past
// kMaxYamlNodes; the count stops at the limit, so refusing costs O(limit) whatever the document.
// Real files are far below the limit (the G1 description is ~1,500 nodes, a job ~100).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>

namespace ikeer::io {

inline constexpr int64_t kMaxYamlNodes = 100000;

// Nodes of `root` (keys, values, sequence items; aliases expanded), counting no further than
// `limit` + 1.
int64_t CountExpandedYamlNodes(const YAML::Node& root, int64_t limit = kMaxYamlNodes);

// "expands to more than 100000 YAML nodes (anchors and aliases repeat ...)" when `root` is too
// large, "" otherwise: the problem for a caller to report with its file and key.
std::string YamlSizeProblem(const YAML::Node& root);

}  // namespace ikeer::io
