#include "retarget/collision_model.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "io/error.h"
#include "retarget/pose.h"
#include "retarget/yaml_file_reader.h"

namespace ikeer::retarget {

SegmentClosestPoints ClosestPointsOnSegments(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                             const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  // Ericson, Real-Time Collision Detection, 5.1.9: minimise ‖p(s) − q(t)‖² over the unit square,
  // first on the infinite lines, then clamping s and recomputing t (and s again if t clamps).
  const Eigen::Vector3d d1 = p1 - p0;
  const Eigen::Vector3d d2 = q1 - q0;
  const Eigen::Vector3d r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  constexpr double kTiny = 1e-18;  // m²: a segment shorter than 1 nm is a point
  double s = 0.0, t = 0.0;
  if (a <= kTiny && e <= kTiny) {
    s = t = 0.0;
  } else if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;  // >= 0; 0 when the segments are parallel
      // Parallel (relative to the lengths): any s works on the lines; start from s = 0.
      s = denom > 1e-12 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  SegmentClosestPoints out;
  out.s = s;
  out.t = t;
  out.c_p = p0 + s * d1;
  out.c_q = q0 + t * d2;
  out.distance = (out.c_p - out.c_q).norm();
  return out;
}

double CapsuleSignedDistance(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, double radius_a,
                             const Eigen::Vector3d& b0, const Eigen::Vector3d& b1,
                             double radius_b) {
  return ClosestPointsOnSegments(a0, a1, b0, b1).distance - radius_a - radius_b;
}

CapsulePairGeometry CapsulePair(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                                double radius_a, const Eigen::Vector3d& b0,
                                const Eigen::Vector3d& b1, double radius_b) {
  const SegmentClosestPoints cp = ClosestPointsOnSegments(a0, a1, b0, b1);
  CapsulePairGeometry g;
  g.c_a = cp.c_p;
  g.c_b = cp.c_q;
  g.d = cp.distance - radius_a - radius_b;
  if (cp.distance > 1e-9) {
    g.n = (cp.c_p - cp.c_q) / cp.distance;
  } else {
    Eigen::Vector3d n = (a1 - a0).cross(b1 - b0);
    if (n.norm() < 1e-12)
      n = (a1 - a0).norm() > 1e-12 ? (a1 - a0).unitOrthogonal() : Eigen::Vector3d::UnitX();
    g.n = n.normalized();
  }
  return g;
}

namespace {

// Every failure reads "collision model <file>: <key>: <problem>".
class YamlReader : public YamlFileReader {
 public:
  explicit YamlReader(std::filesystem::path path)
      : YamlFileReader(std::move(path), "collision model") {}
};

std::pair<std::string, std::string> Sorted(std::string a, std::string b) {
  if (b < a) std::swap(a, b);
  return {std::move(a), std::move(b)};
}

}  // namespace

CollisionModel CollisionModel::Load(const std::filesystem::path& path, const RobotModel& model) {
  const YamlReader reader(path);
  const YAML::Node root = reader.Load();
  if (!root.IsMap()) reader.Fail("(top level)", "must be a mapping");
  reader.CheckKeys(root, "", {"capsules", "ignore_pairs"});

  CollisionModel m;
  m.path_ = path;
  const YAML::Node capsules = reader.Require(root, "", "capsules");
  if (!capsules.IsMap() || capsules.size() == 0) {
    reader.Fail("capsules", "must be a non-empty mapping of link -> list of {a, b, radius}");
  }
  std::set<std::string> links_with_capsules;
  for (const auto& entry : capsules) {
    const std::string link = reader.Key(entry.first, "capsules");
    const std::string key = "capsules." + link;
    if (!model.HasFrame(link)) {
      reader.Fail(key, "link '" + link + "' is not in URDF " + model.source());
    }
    if (!entry.second.IsSequence() || entry.second.size() == 0) {
      reader.Fail(key, "must be a non-empty list of {a, b, radius}");
    }
    const int frame = model.FrameIndex(link);
    const RobotModel::Frame& f = model.frame(frame);
    for (size_t i = 0; i < entry.second.size(); ++i) {
      const YAML::Node c = entry.second[i];
      const std::string ckey = key + "[" + std::to_string(i) + "]";
      reader.CheckKeys(c, ckey, {"a", "b", "radius"});
      const Eigen::Vector3d p_LA = reader.Vector3(reader.Require(c, ckey, "a"), ckey + ".a");
      const Eigen::Vector3d p_LB = reader.Vector3(reader.Require(c, ckey, "b"), ckey + ".b");
      for (const auto& [name, v] :
           {std::pair<const char*, const Eigen::Vector3d*>{"a", &p_LA}, {"b", &p_LB}}) {
        if (!v->allFinite()) reader.Fail(ckey + "." + name, "must be finite numbers (metres)");
      }
      const double radius = reader.Number(reader.Require(c, ckey, "radius"), ckey + ".radius");
      if (!(radius > 0.0)) reader.Fail(ckey + ".radius", "must be > 0 (metres)");
      CollisionCapsule capsule;
      capsule.link = link;
      capsule.frame = frame;
      capsule.body = f.body;
      capsule.p_BA = TransformPoint(f.X_BF, p_LA);
      capsule.p_BB = TransformPoint(f.X_BF, p_LB);
      capsule.radius = radius;
      m.capsules_.push_back(capsule);
    }
    links_with_capsules.insert(link);
  }

  std::set<std::pair<std::string, std::string>> ignored;
  if (const YAML::Node pairs = root["ignore_pairs"]) {
    if (!pairs.IsSequence()) reader.Fail("ignore_pairs", "must be a list of [link, link] pairs");
    for (size_t i = 0; i < pairs.size(); ++i) {
      const std::string key = "ignore_pairs[" + std::to_string(i) + "]";
      const std::vector<std::string> pair = reader.StringList(pairs[i], key);
      if (pair.size() != 2) reader.Fail(key, "must name exactly two links");
      for (const std::string& link : pair) {
        if (!model.HasFrame(link)) {
          reader.Fail(key, "link '" + link + "' is not in URDF " + model.source());
        }
        if (links_with_capsules.count(link) == 0) {
          reader.Fail(key, "link '" + link + "' has no capsules under capsules");
        }
      }
      if (pair[0] == pair[1]) reader.Fail(key, "names the same link twice");
      if (ignored.insert(Sorted(pair[0], pair[1])).second) {
        m.ignored_.push_back(Sorted(pair[0], pair[1]));
      }
    }
  }

  for (int a = 0; a < m.num_capsules(); ++a) {
    for (int b = a + 1; b < m.num_capsules(); ++b) {
      const CollisionCapsule& ca = m.capsules_[a];
      const CollisionCapsule& cb = m.capsules_[b];
      if (ca.body == cb.body) continue;  // rigidly joined: their distance never changes
      if (ignored.count(Sorted(ca.link, cb.link)) > 0) continue;
      m.pairs_.emplace_back(a, b);
    }
  }
  return m;
}

std::vector<double> CollisionModel::PairDistances(const RobotData<double>& data) const {
  if (!capsules_.empty()) {
    int max_body = 0;
    for (const CollisionCapsule& c : capsules_) max_body = std::max(max_body, c.body);
    if (static_cast<size_t>(max_body) >= data.X_WB.size()) {
      throw Error("collision model " + path_.string() + ": RobotData has " +
                  std::to_string(data.X_WB.size()) + " bodies, capsules need body " +
                  std::to_string(max_body) + " (FK of another robot?)");
    }
  }
  std::vector<Eigen::Vector3d> p_WA(capsules_.size()), p_WB(capsules_.size());
  for (size_t i = 0; i < capsules_.size(); ++i) {
    const Pose<double>& X_WBody = data.X_WB[static_cast<size_t>(capsules_[i].body)];
    p_WA[i] = TransformPoint(X_WBody, capsules_[i].p_BA);
    p_WB[i] = TransformPoint(X_WBody, capsules_[i].p_BB);
  }
  std::vector<double> out;
  out.reserve(pairs_.size());
  for (const auto& [a, b] : pairs_) {
    out.push_back(CapsuleSignedDistance(p_WA[a], p_WB[a], capsules_[a].radius, p_WA[b], p_WB[b],
                                        capsules_[b].radius));
  }
  return out;
}

SelfContact CollisionModel::Deepest(const RobotData<double>& data) const {
  const std::vector<double> d = PairDistances(data);
  SelfContact out;
  if (d.empty()) {
    out.depth_m = -std::numeric_limits<double>::infinity();
    return out;
  }
  const size_t i = static_cast<size_t>(std::min_element(d.begin(), d.end()) - d.begin());
  out.depth_m = -d[i];
  out.capsule_a = pairs_[i].first;
  out.capsule_b = pairs_[i].second;
  return out;
}

}  // namespace ikeer::retarget
