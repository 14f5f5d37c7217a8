#include "io/yaml_repeated_keys.h"

#include <map>
#include <vector>

#include "io/yaml_limits.h"

namespace ikeer::io {
namespace {

// A node to visit and where it sits: its path is built only for a finding (deeply nested
// documents would make every path string O(depth)).
struct Pending {
  YAML::Node node;
  int step;  // index into `steps`, -1 for the root
};
struct Step {
  int parent;           // index into `steps`, -1 under the root
  std::string segment;  // "key" (a mapping entry) or "[i]" (a sequence item)
};

std::string PathOf(const std::vector<Step>& steps, int step) {
  std::vector<const std::string*> segments;
  for (int s = step; s >= 0; s = steps[s].parent) segments.push_back(&steps[s].segment);
  std::string path;
  for (auto it = segments.rbegin(); it != segments.rend(); ++it) {
    if (!path.empty() && (*it)->front() != '[') path += '.';
    path += **it;
  }
  return path;
}

int LineOf(const YAML::Node& node) { return node.Mark().is_null() ? 0 : node.Mark().line + 1; }

}  // namespace

std::optional<YamlRepeatedKey> FindRepeatedYamlKey(const YAML::Node& root) {
  std::vector<Step> steps;
  std::vector<Pending> todo{{root, -1}};
  int64_t visited = 0;
  while (!todo.empty() && visited <= kMaxYamlNodes) {
    const Pending p = todo.back();
    todo.pop_back();
    ++visited;
    std::vector<Pending> children;
    if (p.node.IsMap()) {
      std::map<std::string, int> first_line;  // key -> line of its first occurrence
      for (const auto& entry : p.node) {
        const YAML::Node key = entry.first;
        if (!key.IsScalar()) continue;  // complex keys are refused by the readers themselves
        steps.push_back({p.step, key.Scalar()});
        const int step = static_cast<int>(steps.size()) - 1;
        if (const auto [seen, inserted] = first_line.emplace(key.Scalar(), LineOf(key));
            !inserted) {
          return YamlRepeatedKey{PathOf(steps, step), LineOf(key), seen->second};
        }
        children.push_back({entry.second, step});
      }
    } else if (p.node.IsSequence()) {
      size_t i = 0;
      for (const auto& item : p.node) {
        steps.push_back({p.step, "[" + std::to_string(i++) + "]"});
        children.push_back({item, static_cast<int>(steps.size()) - 1});
      }
    }
    // Reversed, so that the walk (a stack) visits the children in document order.
    todo.insert(todo.end(), children.rbegin(), children.rend());
  }
  return std::nullopt;
}

std::string RepeatedKeyProblem(const YamlRepeatedKey& repeated, bool name_line) {
  std::string where;
  if (name_line && repeated.line > 0) where = "line " + std::to_string(repeated.line);
  if (repeated.first_line > 0) {
    where += (where.empty() ? "" : "; ") + std::string("first on line ") +
             std::to_string(repeated.first_line);
  }
  return "given twice" + (where.empty() ? std::string() : " (" + where + ")") +
         "; a key may appear once in a mapping";
}

}  // namespace ikeer::io
