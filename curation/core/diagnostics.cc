#include "curation/core/diagnostics.h"

#include <sstream>

namespace ikeer::curation {

std::string Diagnostic::ToString() const {
  std::ostringstream out;
  if (!file.empty()) {
    out << file;
    if (line > 0) out << ":" << line;
    out << ": ";
  }
  if (!key.empty()) out << key << ": ";
  out << message;
  return out.str();
}

namespace {
std::string JoinDiagnostics(const std::vector<Diagnostic>& diagnostics) {
  std::ostringstream out;
  out << "configuration error" << (diagnostics.size() > 1 ? "s" : "") << ":";
  for (const Diagnostic& d : diagnostics) out << "\n  " << d.ToString();
  return out.str();
}
}  // namespace

ConfigError::ConfigError(std::vector<Diagnostic> diagnostics)
    : Error(JoinDiagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

void Diagnostics::Add(const YAML::Node& node, const std::string& key, const std::string& message) {
  int line = 0;
  if (node.IsDefined() && node.Mark().line >= 0 && !node.Mark().is_null()) {
    line = node.Mark().line + 1;
  }
  Add(line, key, message);
}

void Diagnostics::Add(int line, const std::string& key, const std::string& message) {
  items_.push_back({file_, line, key, message});
}

void Diagnostics::ThrowIfAny() const {
  if (!items_.empty()) throw ConfigError(items_);
}

}  // namespace ikeer::curation
