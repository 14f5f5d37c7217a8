#include "io/yaml_limits.h"

#include <vector>

namespace ikeer::io {

int64_t CountExpandedYamlNodes(const YAML::Node& root, int64_t limit) {
  // Iterative: a deeply nested document must not overflow the stack here either.
  std::vector<YAML::Node> todo{root};
  int64_t count = 0;
  while (!todo.empty() && count <= limit) {
    const YAML::Node node = todo.back();
    todo.pop_back();
    ++count;
    if (node.IsMap()) {
      for (auto it = node.begin(); it != node.end(); ++it) {
        todo.push_back(it->first);
        todo.push_back(it->second);
      }
    } else if (node.IsSequence()) {
      for (auto it = node.begin(); it != node.end(); ++it) todo.push_back(*it);
    }
  }
  return count;
}

std::string YamlSizeProblem(const YAML::Node& root) {
  if (CountExpandedYamlNodes(root) <= kMaxYamlNodes) return "";
  return "expands to more than " + std::to_string(kMaxYamlNodes) +
         " YAML nodes once anchors and aliases are resolved (a \"YAML bomb\"?); refusing to read "
         "it";
}

}  // namespace ikeer::io
