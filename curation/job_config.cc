// The job file's schema and its validation (~690 lines; one concept): every section's
// declared keys, the --set overrides and the cross-section checks that need all of them.
#include "curation/job_config.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "curation/core/diagnostics.h"
#include "curation/core/products.h"
#include "curation/exports/sample_exports.h"
#include "curation/stage_graph.h"
#include "io/bvh_fk.h"
#include "io/hash.h"
#include "io/yaml_limits.h"
#include "io/yaml_repeated_keys.h"

namespace ikeer::curation {
namespace fs = std::filesystem;

const ParamDecls& CorpusDecls() {
  static const ParamDecls decls = [] {
    ParamDecls d;
    d.String("format", "beat2",
             "corpus layout: beat2 (a BEAT2 language folder), amass (a tree of AMASS .npz), bvh "
             "(a tree of .bvh)",
             {"beat2", "amass", "bvh"})
        .String("path", "", "corpus folder (e.g. a BEAT2 language folder beat_english_v2.0.0)")
        .StringList("splits", {}, "splits to take (train/val/test/additional); empty = all")
        .StringList("speakers", {}, "speaker ids or names to take; empty = all")
        .StringList("ids", {}, "glob patterns on sequence ids to take; empty = all")
        .StringList("exclude_ids", {}, "glob patterns on sequence ids to leave out")
        .Int("limit", 0, 0, 1'000'000'000, "take at most this many sequences (0 = all)")
        .Double("fps", 0.0, 0.0, 1000.0,
                "resample every sequence to this rate on load (slerp/lerp); 0 = keep the file's")
        .String("skeleton_map", "",
                "bvh: skeleton map YAML (SMPL-X joint <- source joint), relative to the job file")
        .Double("unit_m", 0.0, 0.0, 1000.0,
                "bvh: metres per file unit (cm 0.01, in 0.0254, CMU 0.0254/0.45); 0 = derive "
                "from subject_height_m")
        .Double("subject_height_m", 0.0, 0.0, 3.0,
                "bvh: the subject's height, to derive the unit when unit_m is 0")
        .String("up", "", "bvh: the files' up axis (+y, -z, ...; empty = +y)")
        .String("forward", "",
                "bvh: the files' forward axis (empty = +z for a Y-up file, -y for a Z-up one)");
    return d;
  }();
  return decls;
}

const ParamDecls& OutputDecls() {
  static const ParamDecls decls = [] {
    ParamDecls d;
    d.String("dir", "", "output folder (--out overrides)")
        .Double("shard_max_mb", 256, 0.001, 1 << 20, "largest shard size before rolling (MiB)")
        .Int("shard_max_samples", 0, 0, 1'000'000'000, "most samples per shard (0 = no limit)")
        .Bool("write_audio", true, "store the audio span of each sample (.audio.wav)")
        .Bool("reports", true, "write reports/<id>.json for every sequence")
        .Bool("gmr_export", false, "also write a GMR-compatible .npz per kept sequence")
        .StringList("exports", {},
                    "per-sample files for tracking-policy trainers: gmr_npz, gmr_pkl (GMR's "
                    "pickle), csv (retargeted CSV), tracking_npz (mjlab/BeyondMimic motion)")
        .Double("tracking_fps", 50.0, 1.0, 1000.0,
                "frame rate of the tracking_npz export (csv_to_npz's --output_fps)");
    return d;
  }();
  return decls;
}

const ParamDecls& RetargetDecls() {
  static const ParamDecls decls = [] {
    const RetargetConfig defaults;
    ParamDecls d;
    d.String("keypoint_map", "keypoint_maps/g1_smplx.yaml",
             "keypoint map YAML (robot <- human correspondence, weights, calibration pose), "
             "relative to the job file; the default is also looked for beside the robot's configs")
        .Double("contact_max_step_m", defaults.contact_max_step_m, 0.0, 1.0,
                "human foot contact: largest ankle/foot joint step per frame at 30 fps (m; "
                "scaled by fps)")
        .Double("contact_height_band_m", defaults.contact_height_band_m, 0.0, 1.0,
                "human foot contact: largest distance of the joint from its ground level (m)")
        .Bool("ground_feet", defaults.ground_feet,
              "on contact frames the robot's foot targets rest level on the floor (sole height "
              "and yaw), not at the scaled human ankle's height and roll")
        .Bool("pin_feet", defaults.pin_feet,
              "on contact frames the robot's foot targets stay where the plant is (mean x, y "
              "and heading over the contact), not sliding with the scaled human ankle")
        .Double("contact_ramp_s", defaults.contact_ramp_s, 0.0, 5.0,
                "the contact weights (grounded foot targets, foot_contact and skating losses) "
                "ramp over this many seconds around each contact change (0: switch)")
        .Double("root_smoothing_s", defaults.root_smoothing_s, 0.0, 5.0,
                "the human root (pelvis) orientation the robot inherits is low-passed over "
                "this many seconds (triangular window; 0: as captured): mocap jitter in it "
                "otherwise shakes the root");
    return d;
  }();
  return decls;
}

const ParamDecls& RunDecls() {
  static const ParamDecls decls = [] {
    ParamDecls d;
    d.Int("threads", 0, 0, 4096, "worker threads (0 = all cores; --threads overrides)")
        .String("progress", "auto", "progress display", {"auto", "bar", "log", "none"});
    return d;
  }();
  return decls;
}

const ParamDecls& TrimDecls() {
  static const ParamDecls decls = [] {
    ParamDecls d;
    d.String("policy", "drop",
             "a drop that names its bad frames: lose the sequence ('drop') or cut the frames out "
             "and keep the clean pieces ('trim')",
             {"drop", "trim"})
        .Double("min_piece_s", 4.0, 0.0, 86400.0, "shortest piece kept (s)")
        .Double("margin_s", 0.5, 0.0, 60.0, "also cut this much around each bad range (s)")
        .Int("max_depth", 3, 1, 16, "how many times a piece may be cut again");
    return d;
  }();
  return decls;
}

int TrimConfig::MinPieceFrames(double fps) const {
  // The tolerance keeps an exact 4.0 s at 30 fps at 120 frames despite rounding of the product.
  return std::max(1, static_cast<int>(std::ceil(min_piece_s * fps - 1e-9)));
}

int TrimConfig::MarginFrames(double fps) const {
  return static_cast<int>(std::llround(margin_s * fps));
}

namespace {

const std::set<std::string> kTopLevelKeys = {"name",    "corpus", "robot",  "retarget", "human",
                                             "plugins", "stages", "output", "run",      "trim"};
const std::set<std::string> kStageKeys = {"stage", "id", "needs", "params"};
const std::set<std::string> kHumanKeys = {"body_model"};

// ---- --set overrides -------------------------------------------------------------------

struct Override {
  std::vector<std::string> path;
  std::string text;
  std::string raw;
};

Override ParseOverride(const std::string& raw, Diagnostics* d) {
  Override o;
  o.raw = raw;
  const size_t eq = raw.find('=');
  if (eq == std::string::npos || eq == 0) {
    d->Add(0, "--set " + raw, "expected key.path=value");
    return o;
  }
  std::string key = raw.substr(0, eq);
  o.text = raw.substr(eq + 1);
  size_t start = 0;
  while (start <= key.size()) {
    size_t dot = key.find('.', start);
    if (dot == std::string::npos) dot = key.size();
    o.path.push_back(key.substr(start, dot - start));
    start = dot + 1;
  }
  return o;
}

// A value given on the command line, as a YAML node without a mark (so messages do not
// point at a line of the file).
YAML::Node OverrideValue(const std::string& text) {
  try {
    YAML::Node parsed = YAML::Load(text);
    if (parsed.IsScalar() || parsed.IsNull()) return YAML::Node(text);
    return parsed;
  } catch (const YAML::Exception&) {
    return YAML::Node(text);
  }
}

void ApplyOverride(YAML::Node root, const Override& o, Diagnostics* d) {
  if (o.path.empty()) return;
  YAML::Node node = root;
  std::string walked;
  for (size_t i = 0; i + 1 < o.path.size(); ++i) {
    const std::string& seg = o.path[i];
    walked += (walked.empty() ? "" : ".") + seg;
    if (node.IsSequence()) {
      // Stages are addressed by id (or stage name), losses by loss name, both by index.
      YAML::Node found;
      bool matched = false;
      for (size_t k = 0; k < node.size(); ++k) {
        YAML::Node e = node[k];
        if (std::to_string(k) == seg ||
            (e.IsMap() && ((e["id"] && e["id"].Scalar() == seg) ||
                           (!e["id"] && e["stage"] && e["stage"].Scalar() == seg) ||
                           (e["loss"] && e["loss"].IsScalar() && e["loss"].Scalar() == seg)))) {
          found.reset(e);
          matched = true;
          break;
        }
      }
      if (!matched) {
        d->Add(0, "--set " + o.raw, "no element '" + seg + "' in " + walked);
        return;
      }
      node.reset(found);  // yaml-cpp: operator= would overwrite the node's content
      continue;
    }
    if (!node.IsMap() && !node.IsNull()) {
      d->Add(0, "--set " + o.raw, walked + " is not a mapping");
      return;
    }
    YAML::Node next = node[seg];
    if (!next.IsDefined() || next.IsNull()) {
      node[seg] = YAML::Node(YAML::NodeType::Map);
      next.reset(node[seg]);
    }
    node.reset(next);
  }
  if (node.IsSequence()) {
    d->Add(0, "--set " + o.raw, "cannot set a key on a list");
    return;
  }
  // `output: x` then `--set output.dir=y`: a key on a scalar (yaml-cpp would throw BadSubscript).
  if (!node.IsMap() && !node.IsNull()) {
    d->Add(0, "--set " + o.raw, walked + " is not a mapping");
    return;
  }
  node[o.path.back()] = OverrideValue(o.text);
}

// ---- helpers ---------------------------------------------------------------------------

void CheckKeys(const YAML::Node& node, const std::set<std::string>& allowed,
               const std::string& where, Diagnostics* d) {
  if (!node.IsMap()) return;
  for (const auto& kv : node) {
    const std::string k = kv.first.Scalar();
    if (allowed.count(k) == 0) {
      std::string known;
      for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
      d->Add(kv.first, where.empty() ? k : where + "." + k, "unknown key (known: " + known + ")");
    }
  }
}

std::string ResolvePath(const std::string& p, const std::string& base) {
  if (p.empty()) return p;
  fs::path path(p);
  if (path.is_relative()) path = fs::path(base) / path;
  return path.lexically_normal().string();
}

bool IsFromOverride(const YAML::Node& node) { return node.IsDefined() && node.Mark().is_null(); }

std::string PathValue(const YAML::Node& node, const std::string& value, const std::string& base) {
  // Values from --set are relative to the working directory, values in the file to its folder.
  return ResolvePath(value, IsFromOverride(node) ? fs::current_path().string() : base);
}

YAML::Node LoadYaml(const std::string& file, const std::vector<std::string>& overrides,
                    Diagnostics* d, const std::string& what) {
  YAML::Node root;
  if (!fs::exists(file)) {
    d->Add(0, "", what + " not found");
    d->ThrowIfAny();
  }
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    d->Add(e.mark.line + 1, "", "YAML syntax error: " + e.msg);
    d->ThrowIfAny();
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) {
    d->Add(root, "", "a " + what + " must be a YAML mapping");
    d->ThrowIfAny();
  }
  // Before any walk of the tree (overrides included: a --set value is YAML too).
  if (const std::string problem = io::YamlSizeProblem(root); !problem.empty()) {
    d->Add(0, "", problem);
    d->ThrowIfAny();
  }
  // yaml-cpp keeps both entries of a repeated key, and which one a check or a --set sees would
  // depend on how it reads the mapping (io/yaml_repeated_keys.h).
  if (const auto repeated = io::FindRepeatedYamlKey(root)) {
    d->Add(repeated->line, repeated->path, io::RepeatedKeyProblem(*repeated, false));
    d->ThrowIfAny();
  }
  for (const std::string& raw : overrides) {
    Override o = ParseOverride(raw, d);
    if (!o.path.empty()) ApplyOverride(root, o, d);
  }
  if (const std::string problem = io::YamlSizeProblem(root); !problem.empty()) {
    d->Add(0, "--set", "with the overrides applied, the " + what + " " + problem);
    d->ThrowIfAny();
  }
  return root;
}

std::vector<std::string> StringListOf(const YAML::Node& node, const std::string& key,
                                      Diagnostics* d) {
  std::vector<std::string> out;
  if (!node.IsDefined() || node.IsNull()) return out;
  if (node.IsScalar()) return {node.Scalar()};
  if (!node.IsSequence()) {
    d->Add(node, key, "expected a list");
    return out;
  }
  for (size_t i = 0; i < node.size(); ++i) {
    if (!node[i].IsScalar()) {
      d->Add(node[i], key + "[" + std::to_string(i) + "]", "expected a string");
      continue;
    }
    out.push_back(node[i].Scalar());
  }
  return out;
}

}  // namespace

std::vector<std::string> ReadPluginList(const std::string& file,
                                        const std::vector<std::string>& overrides) {
  const std::string abs = fs::absolute(file).lexically_normal().string();
  Diagnostics d(abs);
  YAML::Node root = LoadYaml(abs, overrides, &d, "job file");
  std::vector<std::string> out;
  YAML::Node plugins = root["plugins"];
  for (const std::string& p : StringListOf(plugins, "plugins", &d)) {
    out.push_back(PathValue(plugins, p, fs::path(abs).parent_path().string()));
  }
  d.ThrowIfAny();
  return out;
}

namespace {

// The keypoint map a job names: absolute as given; else relative to where it was written (the
// job's folder, or the working directory for --set); for the default value also the configs
// folder the robot description lives in. Problems go to `d` with every place tried.
std::string ResolveKeypointMap(const YAML::Node& node, const Params& p, const JobConfig& job,
                               Diagnostics* d) {
  const std::string given = p.GetString("keypoint_map");
  std::vector<fs::path> tried;
  if (fs::path(given).is_absolute()) {
    tried.push_back(given);
  } else {
    tried.push_back(PathValue(node, given, job.base_dir));
    if (!p.IsSet("keypoint_map") && !job.robot.empty()) {
      tried.push_back(fs::path(job.robot).parent_path().parent_path().parent_path() / given);
    }
  }
  for (const fs::path& candidate : tried) {
    if (fs::exists(candidate)) return candidate.lexically_normal().string();
  }
  std::string list;
  for (const fs::path& t : tried) list += (list.empty() ? "" : ", ") + t.string();
  d->Add(node.IsDefined() ? node : YAML::Node(), "retarget.keypoint_map",
         "keypoint map '" + given + "' not found (tried " + list + ")");
  return "";
}

// Every stage's needed products must be made by a stage that runs before it.
void CheckProducts(const std::vector<StageConfig>& ordered, const StageRegistry& registry,
                   Diagnostics* d) {
  std::set<std::string> made;
  for (size_t i = 0; i < ordered.size(); ++i) {
    const StageConfig& sc = ordered[i];
    const StageInfo* info = registry.Find(sc.stage);
    if (info == nullptr) continue;
    for (const std::string& need : info->needs_products) {
      if (made.count(need)) continue;
      std::string makers;
      for (const std::string& name : registry.Names()) {
        const StageInfo* other = registry.Find(name);
        for (const std::string& p : other->makes_products) {
          if (p == need) makers += (makers.empty() ? "" : ", ") + name;
        }
      }
      const std::string what = ProductDescription(need);
      d->Add(sc.line, "stages (" + sc.id + ")",
             "needs the product '" + need + "'" + (what.empty() ? "" : " (" + what + ")") +
                 ", which no stage before it makes" +
                 (makers.empty() ? "" : "; add one of: " + makers + " (and `needs:` it)"));
    }
    for (const std::string& p : info->makes_products) made.insert(p);
  }
}

}  // namespace

CorpusConfig ParseCorpusConfig(const YAML::Node& root, const std::string& base_dir,
                               Diagnostics* d) {
  CorpusConfig c;
  // A missing key of a const node is an invalid node, on which IsMap() throws yaml-cpp's
  // InvalidNode; a job without `corpus:` must get the message below instead.
  const YAML::Node found = root["corpus"];
  const bool present = found.IsDefined();
  YAML::Node n = present ? found : YAML::Node();
  if (!present || !n.IsMap()) {
    d->Add(present ? n : root, "corpus", "required mapping (format, path, ...)");
  }
  Params p = ResolveParams(CorpusDecls(), n.IsMap() ? n : YAML::Node(), "corpus", d);
  c.format = p.GetString("format");
  c.path = PathValue(n.IsMap() ? n["path"] : YAML::Node(), p.GetString("path"), base_dir);
  c.splits = p.GetStringList("splits");
  c.speakers = p.GetStringList("speakers");
  c.ids = p.GetStringList("ids");
  c.exclude_ids = p.GetStringList("exclude_ids");
  c.limit = p.GetInt("limit");
  c.fps = p.GetDouble("fps");
  c.unit_m = p.GetDouble("unit_m");
  c.subject_height_m = p.GetDouble("subject_height_m");
  c.up = p.GetString("up");
  c.forward = p.GetString("forward");
  const YAML::Node none;
  auto node = [&](const char* key) { return n.IsMap() && n[key] ? n[key] : n.IsMap() ? n : none; };
  if (c.format == "bvh") {
    if (p.GetString("skeleton_map").empty()) {
      d->Add(node("skeleton_map"), "corpus.skeleton_map",
             "required for a bvh corpus: the skeleton map naming, for each SMPL-X joint, the "
             "file's joint (e.g. skeleton_maps/cmu.yaml)");
    } else {
      c.skeleton_map = PathValue(node("skeleton_map"), p.GetString("skeleton_map"), base_dir);
      if (!fs::exists(c.skeleton_map)) {
        d->Add(node("skeleton_map"), "corpus.skeleton_map", "file not found: " + c.skeleton_map);
      }
    }
    if (c.unit_m <= 0 && c.subject_height_m <= 0) {
      d->Add(node("unit_m"), "corpus.unit_m",
             "a bvh corpus needs unit_m (metres per file unit) or subject_height_m");
    }
    try {
      const io::Axis up = c.up.empty() ? io::Axis::kPosY : io::ParseAxis(c.up, "corpus.up");
      const io::Axis fwd =
          c.forward.empty() ? io::DefaultForward(up) : io::ParseAxis(c.forward, "corpus.forward");
      io::BvhToRobotRotation(up, fwd);
    } catch (const Error& e) {
      d->Add(node(c.forward.empty() ? "up" : "forward"),
             c.forward.empty() ? "corpus.up" : "corpus.forward", e.what());
    }
  } else {
    for (const char* key : {"skeleton_map", "unit_m", "subject_height_m", "up", "forward"}) {
      if (p.IsSet(key)) {
        d->Add(node(key), std::string("corpus.") + key,
               "only a bvh corpus takes this (format is " + c.format + ")");
      }
    }
  }
  if (n.IsMap() && c.path.empty()) {
    d->Add(n, "corpus.path", "required: the corpus folder");
  }
  for (const std::string& s : c.splits) {
    if (s != "train" && s != "val" && s != "test" && s != "additional") {
      d->Add(n["splits"], "corpus.splits",
             "unknown split '" + s + "' (train, val, test, additional)");
    }
  }
  return c;
}

YAML::Node LoadConfigYaml(const std::string& file, const std::vector<std::string>& overrides,
                          Diagnostics* d, const std::string& what) {
  return LoadYaml(file, overrides, d, what);
}

JobConfig LoadJobConfig(const std::string& file, const std::vector<std::string>& overrides,
                        const StageRegistry& registry, const Extensions* extensions) {
  JobConfig job;
  job.file = fs::absolute(file).lexically_normal().string();
  job.base_dir = fs::path(job.file).parent_path().string();
  Diagnostics d(job.file);
  YAML::Node root = LoadYaml(job.file, overrides, &d, "job file");
  CheckKeys(root, kTopLevelKeys, "", &d);

  job.name = root["name"] && root["name"].IsScalar() ? root["name"].Scalar()
                                                     : fs::path(job.file).stem().string();

  job.corpus = ParseCorpusConfig(root, job.base_dir, &d);

  // robot, human, plugins
  if (YAML::Node r = root["robot"]; r.IsDefined() && !r.IsNull()) {
    if (!r.IsScalar()) {
      d.Add(r, "robot", "expected the path of a robot.yaml");
    } else {
      job.robot = PathValue(r, r.Scalar(), job.base_dir);
      if (!fs::exists(job.robot)) d.Add(r, "robot", "file not found: " + job.robot);
    }
  }
  if (YAML::Node h = root["human"]; h.IsDefined() && !h.IsNull()) {
    if (!h.IsMap()) {
      d.Add(h, "human", "expected a mapping");
    } else {
      CheckKeys(h, kHumanKeys, "human", &d);
      if (YAML::Node bm = h["body_model"];
          bm.IsDefined() && bm.IsScalar() && !bm.Scalar().empty()) {
        job.body_model = PathValue(bm, bm.Scalar(), job.base_dir);
        if (!fs::exists(job.body_model)) {
          d.Add(bm, "human.body_model", "file not found: " + job.body_model);
        }
      }
    }
  }
  {
    YAML::Node pl = root["plugins"];
    for (const std::string& p : StringListOf(pl, "plugins", &d)) {
      job.plugins.push_back(PathValue(pl, p, job.base_dir));
    }
  }

  // stages
  std::vector<StageConfig> written;
  {
    YAML::Node s = root["stages"];
    if (!s.IsDefined() || !s.IsSequence() || s.size() == 0) {
      d.Add(s.IsDefined() ? s : root, "stages", "required: a non-empty list of stages");
    } else {
      std::set<std::string> ids;
      for (size_t i = 0; i < s.size(); ++i) {
        YAML::Node e = s[i];
        const std::string where = "stages[" + std::to_string(i) + "]";
        if (e.IsScalar()) {  // shorthand: "- load"
          YAML::Node m(YAML::NodeType::Map);
          m["stage"] = e.Scalar();
          e = m;
        }
        if (!e.IsMap() || !e["stage"] || !e["stage"].IsScalar()) {
          d.Add(s[i], where, "expected a mapping with 'stage: <name>'");
          continue;
        }
        CheckKeys(e, kStageKeys, where, &d);
        StageConfig sc;
        sc.stage = e["stage"].Scalar();
        sc.id = e["id"] && e["id"].IsScalar() ? e["id"].Scalar() : sc.stage;
        sc.line = s[i].Mark().is_null() ? 0 : s[i].Mark().line + 1;
        const std::string label = where + " (" + sc.id + ")";
        const StageInfo* info = registry.Find(sc.stage);
        if (info == nullptr) {
          std::string known;
          for (const auto& n : registry.Names()) known += (known.empty() ? "" : ", ") + n;
          d.Add(e["stage"], label + ".stage",
                "unknown stage '" + sc.stage + "' (known: " + known + "; plug-ins add more)");
          continue;
        }
        if (!ids.insert(sc.id).second) {
          d.Add(e, label + ".id", "duplicate stage id '" + sc.id + "' (give one an id:)");
        }
        if (e["needs"]) {
          sc.needs = StringListOf(e["needs"], label + ".needs", &d);
        } else if (!info->default_needs.empty()) {
          sc.needs = info->default_needs;
        } else if (!written.empty()) {
          sc.needs = {written.back().id};
        }
        sc.params = ResolveParams(info->params, e["params"], label + ".params", &d);
        if (info->validate) info->validate(sc.params, label + ".params", extensions, &d);
        written.push_back(std::move(sc));
      }
    }
  }
  if (d.empty()) {
    try {
      job.stages = OrderStages(written);
      CheckProducts(job.stages, registry, &d);
    } catch (const Error& e) {
      d.Add(root["stages"], "stages", e.what());
    }
  }

  // retarget (read with a robot; without one no stage can use it)
  {
    YAML::Node n = root["retarget"];
    Params p = ResolveParams(RetargetDecls(), n, "retarget", &d);
    job.retarget.contact_max_step_m = p.GetDouble("contact_max_step_m");
    job.retarget.contact_height_band_m = p.GetDouble("contact_height_band_m");
    job.retarget.ground_feet = p.GetBool("ground_feet");
    job.retarget.pin_feet = p.GetBool("pin_feet");
    job.retarget.root_smoothing_s = p.GetDouble("root_smoothing_s");
    job.retarget.contact_ramp_s = p.GetDouble("contact_ramp_s");
    if (!job.robot.empty() && fs::exists(job.robot)) {
      job.retarget.keypoint_map =
          ResolveKeypointMap(n.IsMap() ? n["keypoint_map"] : YAML::Node(), p, job, &d);
    }
  }

  // output, run
  {
    YAML::Node n = root["output"];
    Params p = ResolveParams(OutputDecls(), n, "output", &d);
    job.output.dir =
        PathValue(n.IsMap() ? n["dir"] : YAML::Node(), p.GetString("dir"), job.base_dir);
    job.output.shard_max_bytes =
        static_cast<int64_t>(p.GetDouble("shard_max_mb") * 1024.0 * 1024.0);
    job.output.shard_max_samples = p.GetInt("shard_max_samples");
    job.output.write_audio = p.GetBool("write_audio");
    job.output.reports = p.GetBool("reports");
    job.output.gmr_export = p.GetBool("gmr_export");
    job.output.tracking_fps = p.GetDouble("tracking_fps");
    // Canonical: known names in ExportFormatNames() order, gmr_npz folded into gmr_export (so
    // `exports: [gmr_npz]` and `gmr_export: true` are the same job and hash).
    const std::vector<std::string>& asked = p.GetStringList("exports");
    for (size_t i = 0; i < asked.size(); ++i) {
      if (IsExportFormat(asked[i])) continue;
      std::string known;
      for (const std::string& f : ExportFormatNames()) known += (known.empty() ? "" : ", ") + f;
      const YAML::Node list = n.IsMap() ? n["exports"] : YAML::Node();
      d.Add(list.IsSequence() && i < list.size() ? list[i] : list,
            "output.exports[" + std::to_string(i) + "]",
            "unknown export '" + asked[i] + "' (known: " + known + ")");
    }
    for (const std::string& f : ExportFormatNames()) {
      if (std::find(asked.begin(), asked.end(), f) == asked.end()) continue;
      if (f == "gmr_npz") {
        job.output.gmr_export = true;
      } else {
        job.output.exports.push_back(f);
      }
    }
  }
  {
    Params p = ResolveParams(RunDecls(), root["run"], "run", &d);
    job.run.threads = p.GetInt("threads");
    job.run.progress = p.GetString("progress");
  }
  {
    Params p = ResolveParams(TrimDecls(), root["trim"], "trim", &d);
    job.trim.policy = p.GetString("policy");
    job.trim.min_piece_s = p.GetDouble("min_piece_s");
    job.trim.margin_s = p.GetDouble("margin_s");
    job.trim.max_depth = p.GetInt("max_depth");
  }
  d.ThrowIfAny();
  return job;
}

nlohmann::json JobConfig::SemanticJson() const {
  nlohmann::json j;
  j["corpus"] = {{"format", corpus.format}, {"path", corpus.path},
                 {"splits", corpus.splits}, {"speakers", corpus.speakers},
                 {"ids", corpus.ids},       {"exclude_ids", corpus.exclude_ids},
                 {"limit", corpus.limit}};
  // Keys added after the first release join only when set, so older jobs keep their hash.
  if (corpus.fps > 0) j["corpus"]["fps"] = corpus.fps;
  if (corpus.format == "bvh") {
    j["corpus"]["skeleton_map"] = corpus.skeleton_map;
    j["corpus"]["unit_m"] = corpus.unit_m;
    j["corpus"]["subject_height_m"] = corpus.subject_height_m;
    j["corpus"]["up"] = corpus.up;
    j["corpus"]["forward"] = corpus.forward;
  }
  j["robot"] = robot;
  if (!robot.empty()) {
    j["retarget"] = {{"keypoint_map", retarget.keypoint_map},
                     {"contact_max_step_m", retarget.contact_max_step_m},
                     {"contact_height_band_m", retarget.contact_height_band_m}};
  }
  j["body_model"] = body_model;
  j["plugins"] = plugins;
  nlohmann::json stages_json = nlohmann::json::array();
  for (const StageConfig& s : stages) {
    nlohmann::json params = nlohmann::json::object();
    for (const auto& [k, v] : s.params.values()) params[k] = FormatParamValue(v);
    stages_json.push_back(
        {{"id", s.id}, {"stage", s.stage}, {"needs", s.needs}, {"params", params}});
  }
  j["stages"] = stages_json;
  j["output"] = {{"shard_max_bytes", output.shard_max_bytes},
                 {"shard_max_samples", output.shard_max_samples},
                 {"write_audio", output.write_audio},
                 {"reports", output.reports},
                 {"gmr_export", output.gmr_export}};
  // Only when asked for, so jobs without them keep their hash (and outputs).
  if (!output.exports.empty()) j["output"]["exports"] = output.exports;
  if (std::find(output.exports.begin(), output.exports.end(), "tracking_npz") !=
      output.exports.end()) {
    j["output"]["tracking_fps"] = output.tracking_fps;
  }
  if (trim.enabled()) {
    j["trim"] = {{"policy", trim.policy},
                 {"min_piece_s", trim.min_piece_s},
                 {"margin_s", trim.margin_s},
                 {"max_depth", trim.max_depth}};
  }
  return j;
}

std::string JobConfig::Hash() const { return io::Sha256Hex(SemanticJson().dump()); }

}  // namespace ikeer::curation
