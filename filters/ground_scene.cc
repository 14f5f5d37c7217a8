#include "filters/ground_scene.h"

#include <octomap/OcTree.h>

#include <bitset>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <utility>

#include "filters/octree_key.h"
#include "io/error.h"
#include "io/format_fixed.h"
#include "io/npy.h"

namespace ikeer::filters {
using io::FormatFixed;

namespace {

namespace fs = std::filesystem;

// Nodes of an OcTree below the root: octomap's trees are 16 levels deep, leaves at depth 16.
constexpr int kTreeDepth = 16;
// FromBoxes refuses boxes that would take more voxels than this (a unit mix-up, mm for m).
constexpr double kMaxBoxVoxels = 5e7;

// The header of a .bt file, parsed the way octomap's AbstractOcTree::readHeader does (first line
// fixed; then `id`, `size`, `res` and `#` comment lines in any order, up to a `data` line).
struct BtHeader {
  std::string id;
  unsigned long long size = 0;
  double res = 0.0;
  size_t data_offset = 0;
};

std::string ParseBtHeader(const std::string& bytes, BtHeader* h) {
  static const std::string kFirstLine = "# Octomap OcTree binary file";
  if (bytes.compare(0, kFirstLine.size(), kFirstLine) != 0) {
    return "not an OctoMap binary tree (the first line is not '" + kFirstLine + "')";
  }
  std::istringstream s(bytes, std::ios::binary);
  std::string line;
  std::getline(s, line);
  bool data = false;
  std::string token;
  while (!data && s >> token) {
    if (token == "data") {
      data = true;
    } else if (token == "id") {
      s >> h->id;
    } else if (token == "size") {
      s >> h->size;
    } else if (token == "res") {
      s >> h->res;
    }
    if (!s) return "unreadable value after '" + token + "' in the header";
    std::getline(s, line);  // the rest of the line (comments, unknown keywords)
  }
  if (!data) return "the header has no 'data' line (truncated?)";
  if (h->id.empty()) return "the header has no 'id'";
  if (!(h->res > 0.0) || !std::isfinite(h->res)) return "the header's res is not positive";
  h->data_offset = s.eof() ? bytes.size() : static_cast<size_t>(s.tellg());
  return "";
}

// Walks one node of the binary stream (octomap's OccupancyOcTreeBase::readBinaryNode layout:
// two bytes of 2-bit child codes, then the nodes of the children that have children, in
// order). Counts every node; false when the stream ends early or nests deeper than the tree.
bool WalkBtNode(const std::string& bytes, int depth, size_t* pos, unsigned long long* nodes) {
  if (*pos + 2 > bytes.size()) return false;
  const std::bitset<8> codes[2] = {static_cast<unsigned char>(bytes[*pos]),
                                   static_cast<unsigned char>(bytes[*pos + 1])};
  *pos += 2;
  bool inner[8];
  for (int i = 0; i < 8; ++i) {
    const bool b0 = codes[i / 4][2 * (i % 4)], b1 = codes[i / 4][2 * (i % 4) + 1];
    inner[i] = b0 && b1;  // 11: has children; 10 free leaf; 01 occupied leaf; 00 none
    if (b0 || b1) ++*nodes;
  }
  for (int i = 0; i < 8; ++i) {
    if (!inner[i]) continue;
    if (depth + 1 >= kTreeDepth) return false;
    if (!WalkBtNode(bytes, depth + 1, pos, nodes)) return false;
  }
  return true;
}

std::string CheckBtStructure(const std::string& bytes, const BtHeader& h) {
  if (h.size == 0) return "";
  size_t pos = h.data_offset;
  unsigned long long nodes = 1;  // the root
  if (!WalkBtNode(bytes, 0, &pos, &nodes)) {
    return "the node data ends early or nests deeper than an octree (truncated or corrupt)";
  }
  if (nodes != h.size) {
    return "the node data holds " + std::to_string(nodes) + " nodes, the header says " +
           std::to_string(h.size) + " (corrupt)";
  }
  return "";
}

bool Occupied(const octomap::OcTree& tree, const octomap::OcTreeKey& key) {
  const octomap::OcTreeNode* n = tree.search(key);
  return n != nullptr && tree.isNodeOccupied(n);
}

}  // namespace

GroundScene GroundScene::FlatFloor(double height_m) {
  Check(std::isfinite(height_m), "GroundScene::FlatFloor: the height is not finite");
  GroundScene s;
  s.floor_z_ = height_m;
  s.source_ = "flat floor";
  return s;
}

GroundScene GroundScene::FromBoxes(const std::vector<Eigen::AlignedBox3d>& solids_W,
                                   double resolution_m) {
  Check(
      resolution_m > 0.0 && std::isfinite(resolution_m),
      "GroundScene::FromBoxes: resolution " + FormatFixed(resolution_m, 6) + " m is not positive");
  auto tree = std::make_unique<octomap::OcTree>(resolution_m);
  const float occupied = tree->getClampingThresMaxLog();
  for (size_t b = 0; b < solids_W.size(); ++b) {
    const Eigen::AlignedBox3d& box = solids_W[b];
    const std::string what = "GroundScene::FromBoxes: box " + std::to_string(b);
    Check(box.min().allFinite() && box.max().allFinite(), what + " is not finite");
    Check(!box.isEmpty(), what + " is empty (min > max)");
    const double voxels = ((box.sizes() / resolution_m).array() + 2.0).prod();
    Check(voxels < kMaxBoxVoxels, what + " spans ~" + FormatFixed(voxels, 0) + " voxels at " +
                                      FormatFixed(resolution_m) + " m");
    octomap::OcTreeKey lo, hi;
    Check(OctreeKeyChecked(*tree, box.min().x(), box.min().y(), box.min().z(), &lo) &&
              OctreeKeyChecked(*tree, box.max().x(), box.max().y(), box.max().z(), &hi),
          what + " lies outside the octree's range at this resolution");
    octomap::OcTreeKey k;
    for (unsigned x = lo[0]; x <= hi[0]; ++x) {
      k[0] = static_cast<octomap::key_type>(x);
      const double cx = tree->keyToCoord(k[0]);
      if (cx < box.min().x() || cx > box.max().x()) continue;
      for (unsigned y = lo[1]; y <= hi[1]; ++y) {
        k[1] = static_cast<octomap::key_type>(y);
        const double cy = tree->keyToCoord(k[1]);
        if (cy < box.min().y() || cy > box.max().y()) continue;
        for (unsigned z = lo[2]; z <= hi[2]; ++z) {
          k[2] = static_cast<octomap::key_type>(z);
          const double cz = tree->keyToCoord(k[2]);
          if (cz < box.min().z() || cz > box.max().z()) continue;
          tree->setNodeValue(k, occupied, /*lazy_eval=*/true);
        }
      }
    }
  }
  tree->updateInnerOccupancy();
  tree->prune();
  return FromTree(std::move(tree), std::to_string(solids_W.size()) + " boxes");
}

GroundScene GroundScene::FromTree(std::unique_ptr<octomap::OcTree> tree, std::string source) {
  Check(tree != nullptr, "GroundScene::FromTree: no tree");
  GroundScene s;
  s.tree_ = std::move(tree);
  s.source_ = source.empty() ? "in-memory tree" : std::move(source);
  return s;
}

GroundScene GroundScene::Load(const fs::path& bt_file) {
  const std::string where = "scene " + bt_file.string() + ": ";
  std::error_code ec;
  Check(fs::is_regular_file(bt_file, ec), where + "file not found");
  std::string bytes;
  {
    std::ifstream in(bt_file, std::ios::binary);
    Check(static_cast<bool>(in), where + "cannot open the file");
    std::ostringstream s;
    s << in.rdbuf();
    Check(!in.bad(), where + "read error");
    bytes = s.str();
  }
  BtHeader h;
  std::string problem = ParseBtHeader(bytes, &h);
  if (problem.empty()) problem = CheckBtStructure(bytes, h);
  Check(problem.empty(), where + problem);
  auto tree = std::make_unique<octomap::OcTree>(h.res);
  std::istringstream in(bytes, std::ios::binary);
  Check(tree->readBinary(in), where + "octomap could not read the tree");
  return FromTree(std::move(tree), bt_file.string());
}

void GroundScene::Save(const fs::path& bt_file) const {
  Check(tree_ != nullptr, "scene " + bt_file.string() + ": a flat floor has no tree to save");
  std::ostringstream out(std::ios::binary);
  Check(tree_->writeBinaryConst(out), "scene " + bt_file.string() + ": octomap could not write");
  io::WriteFileAtomically(bt_file.string(), out.str());
}

GroundScene GroundScene::Shifted(double dz) const {
  Check(std::isfinite(dz), "GroundScene::Shifted: the offset is not finite");
  GroundScene s = *this;
  if (tree_) {
    s.offset_z_ += dz;
  } else {
    s.floor_z_ += dz;
  }
  return s;
}

GroundScene GroundScene::WithMaxDrop(double max_drop_m) const {
  Check(max_drop_m > 0.0 && std::isfinite(max_drop_m),
        "GroundScene::WithMaxDrop: " + FormatFixed(max_drop_m) + " m is not positive");
  GroundScene s = *this;
  s.max_drop_ = max_drop_m;
  return s;
}

std::optional<double> GroundScene::GroundHeightBelow(const Eigen::Vector3d& p_W) const {
  if (!p_W.allFinite()) return std::nullopt;
  if (!tree_) {
    if (p_W.z() - floor_z_ > max_drop_) return std::nullopt;
    return floor_z_;
  }
  const octomap::OcTree& tree = *tree_;
  const double res = tree.getResolution();
  const double z = p_W.z() - offset_z_;  // in the tree's own frame
  octomap::OcTreeKey key;
  if (!OctreeKeyChecked(tree, p_W.x(), p_W.y(), z, &key)) return std::nullopt;
  const int max_steps = static_cast<int>(std::ceil(max_drop_ / res));

  if (Occupied(tree, key)) {  // buried: climb to the top of this solid column
    octomap::OcTreeKey k = key;
    for (int i = 0; i < max_steps && Occupied(tree, k); ++i) {
      octomap::OcTreeKey up = k;
      if (!tree.coordToKeyChecked(tree.keyToCoord(k[2]) + res, up[2])) break;
      k = up;
    }
    const double top = tree.keyToCoord(k[2]) + (Occupied(tree, k) ? 0.5 : -0.5) * res;
    return top + offset_z_;
  }

  // In air: the library's ray cast, straight down. Keep the ray inside the key range (octomap
  // warns on stderr when a ray runs out of the tree).
  // The ray starts at the centre of p's voxel, so rounding p to float cannot move the start
  // into the voxel above.
  const octomap::point3d origin = tree.keyToCoord(key);
  const double lowest = tree.keyToCoord(static_cast<octomap::key_type>(0)) + res;
  const double range = std::min(max_drop_, static_cast<double>(origin.z()) - lowest);
  if (range <= 0.0) return std::nullopt;
  octomap::point3d end;
  if (!tree.castRay(origin, octomap::point3d(0.f, 0.f, -1.f), end, /*ignoreUnknown=*/true, range)) {
    return std::nullopt;
  }
  const octomap::OcTreeKey hit = tree.coordToKey(end);
  return tree.keyToCoord(hit[2]) + 0.5 * res + offset_z_;
}

double GroundScene::resolution_m() const { return tree_ ? tree_->getResolution() : 0.0; }

size_t GroundScene::occupied_leaves() const {
  if (!tree_) return 0;
  size_t n = 0;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (tree_->isNodeOccupied(*it)) ++n;
  }
  return n;
}

std::string GroundScene::Describe() const {
  if (!tree_) return "flat floor at z = " + FormatFixed(floor_z_) + " m";
  std::string s = "OctoMap scene " + source_ + " (res " + FormatFixed(resolution_m()) + " m";
  if (offset_z_ != 0.0) {
    s += ", shifted " + std::string(offset_z_ > 0 ? "+" : "") + FormatFixed(offset_z_) + " m";
  }
  return s + ")";
}

}  // namespace ikeer::filters
