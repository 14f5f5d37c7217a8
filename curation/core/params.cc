#include "curation/core/params.h"

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "io/error.h"

namespace ikeer::curation {

const char* ParamTypeName(ParamType type) {
  switch (type) {
    case ParamType::kBool:
      return "bool";
    case ParamType::kInt:
      return "int";
    case ParamType::kDouble:
      return "double";
    case ParamType::kString:
      return "string";
    case ParamType::kDoubleList:
      return "list of double";
    case ParamType::kStringList:
      return "list of string";
    case ParamType::kMapList:
      return "list of mappings";
  }
  return "?";
}

namespace {

std::string FormatDouble(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream out;
  out << std::setprecision(10) << v;
  return out.str();
}

}  // namespace

std::string FormatParamValue(const ParamValue& value) {
  struct Visitor {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return FormatDouble(d); }
    std::string operator()(const std::string& s) const { return "\"" + s + "\""; }
    std::string operator()(const std::vector<double>& v) const {
      std::string out = "[";
      for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + FormatDouble(v[i]);
      return out + "]";
    }
    std::string operator()(const std::vector<std::string>& v) const {
      std::string out = "[";
      for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + v[i];
      return out + "]";
    }
    std::string operator()(const MapList& v) const {
      std::string out = "[";
      for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + v[i].yaml;
      return out + "]";
    }
  };
  return std::visit(Visitor{}, value);
}

std::string FormatParamRange(const ParamSpec& spec) {
  if (!spec.choices.empty()) {
    std::string out = "{";
    for (size_t i = 0; i < spec.choices.size(); ++i) out += (i ? ", " : "") + spec.choices[i];
    return out + "}";
  }
  if (spec.min || spec.max) {
    return "[" + (spec.min ? FormatDouble(*spec.min) : std::string("-inf")) + ", " +
           (spec.max ? FormatDouble(*spec.max) : std::string("inf")) + "]";
  }
  return "";
}

ParamDecls& ParamDecls::Add(ParamSpec spec) {
  Check(Find(spec.name) == nullptr, "parameter '" + spec.name + "' declared twice");
  specs_.push_back(std::move(spec));
  return *this;
}

const ParamSpec* ParamDecls::Find(const std::string& name) const {
  for (const ParamSpec& s : specs_) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

ParamDecls& ParamDecls::Bool(std::string name, bool def, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kBool;
  s.default_value = def;
  s.doc = std::move(doc);
  return Add(std::move(s));
}

ParamDecls& ParamDecls::Int(std::string name, int64_t def, int64_t min, int64_t max,
                            std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kInt;
  s.default_value = def;
  s.min = static_cast<double>(min);
  s.max = static_cast<double>(max);
  s.doc = std::move(doc);
  Check(def >= min && def <= max, "default of '" + s.name + "' outside its range");
  return Add(std::move(s));
}

ParamDecls& ParamDecls::Double(std::string name, double def, double min, double max,
                               std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kDouble;
  s.default_value = def;
  s.min = min;
  s.max = max;
  s.doc = std::move(doc);
  Check(def >= min && def <= max, "default of '" + s.name + "' outside its range");
  return Add(std::move(s));
}

ParamDecls& ParamDecls::String(std::string name, std::string def, std::string doc,
                               std::vector<std::string> choices) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kString;
  s.default_value = std::move(def);
  s.choices = std::move(choices);
  s.doc = std::move(doc);
  return Add(std::move(s));
}

ParamDecls& ParamDecls::DoubleList(std::string name, std::vector<double> def, std::string doc,
                                   int size, std::optional<double> min, std::optional<double> max) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kDoubleList;
  s.default_value = std::move(def);
  s.list_size = size;
  s.min = min;
  s.max = max;
  s.doc = std::move(doc);
  return Add(std::move(s));
}

ParamDecls& ParamDecls::StringList(std::string name, std::vector<std::string> def,
                                   std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kStringList;
  s.default_value = std::move(def);
  s.doc = std::move(doc);
  return Add(std::move(s));
}

namespace {

// A YAML node as one line of flow-style YAML (stable text for hashing and listings).
std::string FlowYaml(const YAML::Node& node) {
  YAML::Emitter out;
  out.SetMapFormat(YAML::Flow);
  out.SetSeqFormat(YAML::Flow);
  out << node;
  return out.c_str();
}

}  // namespace

ParamDecls& ParamDecls::MapList(std::string name, const std::string& def_yaml, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kMapList;
  curation::MapList def;
  const YAML::Node node = YAML::Load(def_yaml);
  Check(node.IsSequence() || node.IsNull(), "default of '" + s.name + "' is not a YAML list");
  for (size_t i = 0; i < node.size(); ++i) {
    Check(node[i].IsMap(), "default of '" + s.name + "' has an entry that is not a mapping");
    def.push_back({FlowYaml(node[i]), 0});
  }
  s.default_value = std::move(def);
  s.doc = std::move(doc);
  return Add(std::move(s));
}

void Params::Set(const std::string& name, ParamValue value, bool from_config) {
  values_[name] = std::move(value);
  if (from_config) set_[name] = true;
}

const ParamValue& Params::Get(const std::string& name, ParamType type) const {
  auto it = values_.find(name);
  // Asking for an undeclared key is a programming error in the component, not a user error.
  Check(it != values_.end(), "internal: parameter '" + name + "' was not declared");
  static constexpr ParamType kIndexType[] = {
      ParamType::kBool,       ParamType::kInt,        ParamType::kDouble, ParamType::kString,
      ParamType::kDoubleList, ParamType::kStringList, ParamType::kMapList};
  Check(kIndexType[it->second.index()] == type,
        "internal: parameter '" + name + "' read as " + ParamTypeName(type));
  return it->second;
}

bool Params::GetBool(const std::string& n) const {
  return std::get<bool>(Get(n, ParamType::kBool));
}
int64_t Params::GetInt(const std::string& n) const {
  return std::get<int64_t>(Get(n, ParamType::kInt));
}
double Params::GetDouble(const std::string& n) const {
  return std::get<double>(Get(n, ParamType::kDouble));
}
const std::string& Params::GetString(const std::string& n) const {
  return std::get<std::string>(Get(n, ParamType::kString));
}
const std::vector<double>& Params::GetDoubleList(const std::string& n) const {
  return std::get<std::vector<double>>(Get(n, ParamType::kDoubleList));
}
const std::vector<std::string>& Params::GetStringList(const std::string& n) const {
  return std::get<std::vector<std::string>>(Get(n, ParamType::kStringList));
}
const MapList& Params::GetMapList(const std::string& n) const {
  return std::get<MapList>(Get(n, ParamType::kMapList));
}

namespace {

// YAML scalars are untyped text; these parse them strictly (no "1.5" for an int, no "yes" for a
// bool surprise: YAML 1.2 core schema booleans only).
std::optional<bool> ParseBool(const std::string& s) {
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  return std::nullopt;
}

std::optional<int64_t> ParseInt(const std::string& s) {
  if (s.empty()) return std::nullopt;
  size_t pos = 0;
  try {
    long long v = std::stoll(s, &pos, 10);
    if (pos != s.size()) return std::nullopt;
    return static_cast<int64_t>(v);
  } catch (...) {
    return std::nullopt;
  }
}

std::optional<double> ParseDouble(const std::string& s) {
  if (s == ".inf" || s == "inf" || s == "+.inf") return std::numeric_limits<double>::infinity();
  if (s == "-.inf" || s == "-inf") return -std::numeric_limits<double>::infinity();
  if (s.empty()) return std::nullopt;
  size_t pos = 0;
  try {
    double v = std::stod(s, &pos);
    if (pos != s.size() || std::isnan(v)) return std::nullopt;
    return v;
  } catch (...) {
    return std::nullopt;
  }
}

void CheckRange(const ParamSpec& spec, double v, const YAML::Node& node, const std::string& key,
                Diagnostics* d, bool* ok) {
  if (spec.min && v < *spec.min) {
    d->Add(node, key,
           "value " + FormatDouble(v) + " is below the minimum " + FormatDouble(*spec.min) + " (" +
               spec.doc + ")");
    *ok = false;
  } else if (spec.max && v > *spec.max) {
    d->Add(node, key,
           "value " + FormatDouble(v) + " is above the maximum " + FormatDouble(*spec.max) + " (" +
               spec.doc + ")");
    *ok = false;
  }
}

std::optional<ParamValue> ConvertValue(const ParamSpec& spec, const YAML::Node& node,
                                       const std::string& key, Diagnostics* d) {
  auto type_error = [&](const std::string& got) {
    d->Add(node, key, std::string("expected ") + ParamTypeName(spec.type) + ", got " + got);
    return std::nullopt;
  };
  const bool is_scalar = node.IsScalar();
  const std::string text = is_scalar ? node.Scalar() : std::string();
  bool ok = true;
  switch (spec.type) {
    case ParamType::kBool: {
      if (!is_scalar) return type_error("a " + std::string(node.IsSequence() ? "list" : "map"));
      auto v = ParseBool(text);
      if (!v) return type_error("'" + text + "'");
      return ParamValue(*v);
    }
    case ParamType::kInt: {
      if (!is_scalar) return type_error("a " + std::string(node.IsSequence() ? "list" : "map"));
      auto v = ParseInt(text);
      if (!v) return type_error("'" + text + "'");
      CheckRange(spec, static_cast<double>(*v), node, key, d, &ok);
      if (!ok) return std::nullopt;
      return ParamValue(*v);
    }
    case ParamType::kDouble: {
      if (!is_scalar) return type_error("a " + std::string(node.IsSequence() ? "list" : "map"));
      auto v = ParseDouble(text);
      if (!v) return type_error("'" + text + "'");
      CheckRange(spec, *v, node, key, d, &ok);
      if (!ok) return std::nullopt;
      return ParamValue(*v);
    }
    case ParamType::kString: {
      if (!is_scalar) return type_error("a " + std::string(node.IsSequence() ? "list" : "map"));
      if (!spec.choices.empty()) {
        bool found = false;
        for (const auto& c : spec.choices) found = found || c == text;
        if (!found) {
          d->Add(node, key, "'" + text + "' is not one of " + FormatParamRange(spec));
          return std::nullopt;
        }
      }
      return ParamValue(text);
    }
    case ParamType::kDoubleList: {
      if (!node.IsSequence()) return type_error(is_scalar ? "'" + text + "'" : "a map");
      std::vector<double> values;
      for (size_t i = 0; i < node.size(); ++i) {
        const std::string ekey = key + "[" + std::to_string(i) + "]";
        auto v = node[i].IsScalar() ? ParseDouble(node[i].Scalar()) : std::nullopt;
        if (!v) {
          d->Add(node[i], ekey, "expected a number");
          ok = false;
          continue;
        }
        CheckRange(spec, *v, node[i], ekey, d, &ok);
        values.push_back(*v);
      }
      if (spec.list_size >= 0 && static_cast<int>(node.size()) != spec.list_size) {
        d->Add(node, key,
               "expected " + std::to_string(spec.list_size) + " numbers, got " +
                   std::to_string(node.size()));
        ok = false;
      }
      if (!ok) return std::nullopt;
      return ParamValue(values);
    }
    case ParamType::kStringList: {
      std::vector<std::string> values;
      if (is_scalar) {  // a single string is accepted as a one-element list
        values.push_back(text);
        return ParamValue(values);
      }
      if (!node.IsSequence()) return type_error("a map");
      for (size_t i = 0; i < node.size(); ++i) {
        if (!node[i].IsScalar()) {
          d->Add(node[i], key + "[" + std::to_string(i) + "]", "expected a string");
          ok = false;
          continue;
        }
        values.push_back(node[i].Scalar());
      }
      if (!ok) return std::nullopt;
      return ParamValue(values);
    }
    case ParamType::kMapList: {
      if (!node.IsSequence()) return type_error(is_scalar ? "'" + text + "'" : "a map");
      MapList values;
      for (size_t i = 0; i < node.size(); ++i) {
        if (!node[i].IsMap()) {
          d->Add(node[i], key + "[" + std::to_string(i) + "]", "expected a mapping");
          ok = false;
          continue;
        }
        const int line = node[i].Mark().is_null() ? 0 : node[i].Mark().line + 1;
        values.push_back({FlowYaml(node[i]), line});
      }
      if (!ok) return std::nullopt;
      return ParamValue(values);
    }
  }
  return std::nullopt;
}

}  // namespace

ParamDecls& ParamDecls::Moved(std::string name, std::string where_now) {
  moved_[std::move(name)] = std::move(where_now);
  return *this;
}

const std::string* ParamDecls::MovedTo(const std::string& name) const {
  auto it = moved_.find(name);
  return it == moved_.end() ? nullptr : &it->second;
}

Params DefaultParams(const ParamDecls& decls) {
  Params p;
  for (const ParamSpec& s : decls.specs()) p.Set(s.name, s.default_value, false);
  return p;
}

Params ResolveParams(const ParamDecls& decls, const YAML::Node& node, const std::string& where,
                     Diagnostics* diagnostics) {
  Params p = DefaultParams(decls);
  if (!node.IsDefined() || node.IsNull()) return p;
  if (!node.IsMap()) {
    diagnostics->Add(node, where, "expected a mapping of parameter names to values");
    return p;
  }
  for (const auto& kv : node) {
    const std::string name = kv.first.Scalar();
    const std::string key = where.empty() ? name : where + "." + name;
    const ParamSpec* spec = decls.Find(name);
    if (const std::string* now = decls.MovedTo(name); spec == nullptr && now != nullptr) {
      diagnostics->Add(kv.first, key, "no longer a parameter here: " + *now);
      continue;
    }
    if (spec == nullptr) {
      std::string known;
      for (const ParamSpec& s : decls.specs()) known += (known.empty() ? "" : ", ") + s.name;
      diagnostics->Add(kv.first, key,
                       "unknown parameter" + (known.empty() ? std::string(" (this takes none)")
                                                            : " (known: " + known + ")"));
      continue;
    }
    if (auto value = ConvertValue(*spec, kv.second, key, diagnostics)) {
      p.Set(name, *value, true);
    }
  }
  return p;
}

}  // namespace ikeer::curation
