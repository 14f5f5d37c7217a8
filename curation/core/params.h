// Declared, range-checked parameters for configurable components (stages, losses).
//
// A component says up front which keys it accepts — name, type, default, range or choices and a
// one-line doc (the OMPL `declareParam` idea) — and the config loader resolves a YAML mapping
// against that declaration: unknown keys, wrong types and out-of-range values are reported with
// the file, line and full key path *before any work starts*. `ikeer stages` prints the same
// declarations, so the documentation cannot drift from the code.
//
//   ParamDecls decls;
//   decls.Double("max_float_s", 1.0, 0.0, 60.0, "longest time both feet may be airborne (s)")
//        .Bool("check_audio", true, "drop sequences whose audio is missing or silent");
//   Params p = ResolveParams(decls, node, where, &diagnostics);
//   double t = p.GetDouble("max_float_s");
//
// Thread-safety: `ParamDecls` and `Params` are immutable after construction and safe to read
// from any number of threads.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "curation/core/diagnostics.h"

namespace ikeer::curation {

enum class ParamType { kBool, kInt, kDouble, kString, kDoubleList, kStringList, kMapList };
const char* ParamTypeName(ParamType type);

// One entry of a kMapList parameter: a YAML mapping kept as (flow-style) YAML text, so a
// component can hold nested, component-defined settings (e.g. ikeer_refine's list of losses,
// each `{loss: name, weight: w, params: {...}}`) that it validates itself (StageInfo::validate).
// `line` is where the entry starts in the job file (1-based; 0 = unknown, e.g. a default).
struct MapListEntry {
  std::string yaml;
  int line = 0;
};
using MapList = std::vector<MapListEntry>;

using ParamValue = std::variant<bool, int64_t, double, std::string, std::vector<double>,
                                std::vector<std::string>, MapList>;

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::kDouble;
  ParamValue default_value;
  std::optional<double> min;  // numeric types and each element of a double list
  std::optional<double> max;
  std::vector<std::string> choices;  // strings: allowed values (empty = any)
  int list_size = -1;                // lists: required length (-1 = any)
  std::string doc;
};

// Renders a value the way it would be written in YAML (for `ikeer stages` and error messages).
std::string FormatParamValue(const ParamValue& value);
// "[0, 10]", "{a, b}", "" — the allowed range of a spec, for listings.
std::string FormatParamRange(const ParamSpec& spec);

class ParamDecls {
 public:
  ParamDecls& Bool(std::string name, bool def, std::string doc);
  ParamDecls& Int(std::string name, int64_t def, int64_t min, int64_t max, std::string doc);
  ParamDecls& Double(std::string name, double def, double min, double max, std::string doc);
  ParamDecls& String(std::string name, std::string def, std::string doc,
                     std::vector<std::string> choices = {});
  ParamDecls& DoubleList(std::string name, std::vector<double> def, std::string doc, int size = -1,
                         std::optional<double> min = std::nullopt,
                         std::optional<double> max = std::nullopt);
  ParamDecls& StringList(std::string name, std::vector<std::string> def, std::string doc);
  // A list of YAML mappings; `def_yaml` is the default as YAML text of a sequence of mappings.
  // Only the shape (a list of mappings) is checked here; the component checks the contents.
  ParamDecls& MapList(std::string name, const std::string& def_yaml, std::string doc);

  // A key this component no longer takes: a config that still sets it gets `where_now` in its
  // error (e.g. "moved to the job's `retarget.keypoint_map`"), not a bare "unknown parameter".
  ParamDecls& Moved(std::string name, std::string where_now);

  const std::vector<ParamSpec>& specs() const { return specs_; }
  const ParamSpec* Find(const std::string& name) const;
  // What Moved() said of `name`, or null.
  const std::string* MovedTo(const std::string& name) const;

 private:
  ParamDecls& Add(ParamSpec spec);
  std::vector<ParamSpec> specs_;
  std::map<std::string, std::string> moved_;
};

// Resolved values of one component: every declared key present (defaults filled in).
class Params {
 public:
  Params() = default;
  bool GetBool(const std::string& name) const;
  int64_t GetInt(const std::string& name) const;
  double GetDouble(const std::string& name) const;
  const std::string& GetString(const std::string& name) const;
  const std::vector<double>& GetDoubleList(const std::string& name) const;
  const std::vector<std::string>& GetStringList(const std::string& name) const;
  const curation::MapList& GetMapList(const std::string& name) const;
  bool Has(const std::string& name) const { return values_.count(name) > 0; }
  // True when the value came from the config rather than the default.
  bool IsSet(const std::string& name) const { return set_.count(name) > 0; }

  const std::map<std::string, ParamValue>& values() const { return values_; }
  void Set(const std::string& name, ParamValue value, bool from_config);

 private:
  const ParamValue& Get(const std::string& name, ParamType type) const;
  std::map<std::string, ParamValue> values_;
  std::map<std::string, bool> set_;
};

// Resolves `node` (a YAML mapping, or null/absent for "all defaults") against `decls`.
// Problems are added to `diagnostics` with `where` (e.g. "stages[2].params") as key prefix;
// the returned Params hold defaults for keys that were wrong.
Params ResolveParams(const ParamDecls& decls, const YAML::Node& node, const std::string& where,
                     Diagnostics* diagnostics);

// The defaults of a declaration, with no config applied.
Params DefaultParams(const ParamDecls& decls);

}  // namespace ikeer::curation
