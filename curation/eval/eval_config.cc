#include "curation/eval/eval_config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "curation/core/diagnostics.h"
#include "curation/core/params.h"
#include "io/yaml_limits.h"

namespace ikeer::curation {
namespace fs = std::filesystem;

namespace {

const std::set<std::string> kTopLevelKeys = {"name",   "corpus",  "variants",
                                             "output", "threads", "align_mode"};
const std::set<std::string> kVariantKeys = {"job", "label"};
const std::set<std::string> kOutputKeys = {"dir"};

// The scalar settings, declared so they are checked (and worded) like a job's parameters.
const ParamDecls& ScalarDecls() {
  static const ParamDecls decls = [] {
    ParamDecls d;
    d.String("name", "", "name of the evaluation (default: the file's stem)")
        .Int("threads", 0, 0, 4096, "worker threads of each variant's run (0 = all cores)")
        .String("align_mode", "paper", "Align/BC mode", {"paper", "corrected"});
    return d;
  }();
  return decls;
}

std::string Known(const std::set<std::string>& keys) {
  std::string known;
  for (const std::string& k : keys) known += (known.empty() ? "" : ", ") + k;
  return known;
}

void CheckKeys(const YAML::Node& node, const std::set<std::string>& allowed,
               const std::string& where, Diagnostics* d) {
  for (const auto& kv : node) {
    const std::string k = kv.first.Scalar();
    if (!allowed.count(k)) {
      d->Add(kv.first, where.empty() ? k : where + "." + k,
             "unknown key (known: " + Known(allowed) + ")");
    }
  }
}

std::string Resolve(const std::string& path, const std::string& base) {
  if (path.empty()) return path;
  fs::path p(path);
  if (p.is_relative()) p = fs::path(base) / p;
  return p.lexically_normal().string();
}

bool ValidLabel(const std::string& label) {
  return !label.empty() && label != "." && label != ".." &&
         std::all_of(label.begin(), label.end(), [](char c) {
           return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
         });
}

void ParseVariants(const YAML::Node& root, EvalConfig* config, Diagnostics* d) {
  const YAML::Node list = root["variants"];
  if (!list.IsDefined() || !list.IsSequence() || list.size() == 0) {
    d->Add(list.IsDefined() ? list : root, "variants",
           "required: a non-empty list of job files (a path, or {job: path, label: name})");
    return;
  }
  std::set<std::string> labels;
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node e = list[i];
    const std::string where = "variants[" + std::to_string(i) + "]";
    // yaml-cpp: a missing key gives an invalid node that assigning or reset() from throws on;
    // take only keys that are there (reset: operator= would copy into the node).
    YAML::Node job, label;
    if (e.IsScalar()) {
      job.reset(e);
    } else if (e.IsMap()) {
      CheckKeys(e, kVariantKeys, where, d);
      if (e["job"]) job.reset(e["job"]);
      if (e["label"]) label.reset(e["label"]);
    }
    if (!job.IsScalar() || job.Scalar().empty()) {
      d->Add(e, where, "expected a job file path, or a mapping with 'job: <path>'");
      continue;
    }
    EvalVariantConfig v;
    v.job_file = Resolve(job.Scalar(), config->base_dir);
    v.line = e.Mark().is_null() ? 0 : e.Mark().line + 1;
    v.label = fs::path(v.job_file).stem().string();
    if (!label.IsNull()) {
      if (!label.IsScalar()) {
        d->Add(label, where + ".label", "expected a name");
      } else {
        v.label = label.Scalar();
      }
    }
    if (!fs::is_regular_file(v.job_file)) {
      d->Add(job, where + ".job", "job file not found: " + v.job_file);
    }
    const YAML::Node& label_at = label.IsNull() ? e : label;
    if (!ValidLabel(v.label)) {
      d->Add(label_at, where + ".label",
             "label '" + v.label + "' must be non-empty [A-Za-z0-9_.-] (it names a folder)");
    } else if (!labels.insert(v.label).second) {
      d->Add(label_at, where + ".label",
             "duplicate label '" + v.label + "' (give one of them a label:)");
    }
    config->variants.push_back(std::move(v));
  }
}

}  // namespace

EvalConfig LoadEvalConfig(const std::string& file, const std::vector<std::string>& overrides) {
  EvalConfig config;
  config.file = fs::absolute(file).lexically_normal().string();
  config.base_dir = fs::path(config.file).parent_path().string();
  Diagnostics d(config.file);
  YAML::Node root = LoadConfigYaml(config.file, overrides, &d, "evaluation file");
  if (!root.IsMap()) {
    d.Add(root, "", "an evaluation file must be a YAML mapping (name, corpus, variants, output)");
    d.ThrowIfAny();
  }
  CheckKeys(root, kTopLevelKeys, "", &d);

  // name, threads, align_mode
  {
    YAML::Node scalars(YAML::NodeType::Map);
    for (const auto& kv : root) {
      if (ScalarDecls().Find(kv.first.Scalar())) scalars.force_insert(kv.first, kv.second);
    }
    const Params p = ResolveParams(ScalarDecls(), scalars, "", &d);
    config.name = p.GetString("name");
    if (config.name.empty()) config.name = fs::path(config.file).stem().string();
    config.threads = p.GetInt("threads");
    config.align_mode = retarget::ParseBeatMode(p.GetString("align_mode"));
  }

  // corpus: as a job's (ParseCorpusConfig), and the folder must exist.
  config.corpus = ParseCorpusConfig(root, config.base_dir, &d);
  if (root["corpus"].IsMap() && !config.corpus.path.empty() &&
      !fs::is_directory(config.corpus.path)) {
    d.Add(root["corpus"]["path"].IsDefined() ? root["corpus"]["path"] : root["corpus"],
          "corpus.path", "not a folder: " + config.corpus.path);
  }

  ParseVariants(root, &config, &d);

  // output
  if (const YAML::Node n = root["output"]; n.IsDefined() && !n.IsNull()) {
    if (!n.IsMap()) {
      d.Add(n, "output", "expected a mapping (dir)");
    } else {
      CheckKeys(n, kOutputKeys, "output", &d);
      if (const YAML::Node dir = n["dir"]; dir.IsDefined()) {
        if (!dir.IsScalar() || dir.Scalar().empty()) {
          d.Add(dir, "output.dir", "expected a folder path");
        } else {
          config.out_dir = Resolve(dir.Scalar(), config.base_dir);
        }
      }
    }
  }
  d.ThrowIfAny();
  return config;
}

std::vector<std::string> CorpusOverrides(const CorpusConfig& corpus) {
  // Lists as JSON arrays: valid YAML flow sequences, with any character quoted safely.
  const auto list = [](const std::vector<std::string>& v) { return nlohmann::json(v).dump(); };
  std::vector<std::string> out = {"corpus.format=" + corpus.format,
                                  "corpus.path=" + corpus.path,
                                  "corpus.splits=" + list(corpus.splits),
                                  "corpus.speakers=" + list(corpus.speakers),
                                  "corpus.ids=" + list(corpus.ids),
                                  "corpus.exclude_ids=" + list(corpus.exclude_ids),
                                  "corpus.limit=" + std::to_string(corpus.limit)};
  out.push_back("corpus.fps=" + nlohmann::json(corpus.fps).dump());
  if (corpus.format == "bvh") {
    out.push_back("corpus.skeleton_map=" + corpus.skeleton_map);
    out.push_back("corpus.unit_m=" + nlohmann::json(corpus.unit_m).dump());
    out.push_back("corpus.subject_height_m=" + nlohmann::json(corpus.subject_height_m).dump());
    if (!corpus.up.empty()) out.push_back("corpus.up=" + corpus.up);
    if (!corpus.forward.empty()) out.push_back("corpus.forward=" + corpus.forward);
  }
  return out;
}

}  // namespace ikeer::curation
