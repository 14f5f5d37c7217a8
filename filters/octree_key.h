// The octree key of a point, range-checked before octomap converts it.
//
// octomap::OcTree::coordToKeyChecked computes (int) floor(coordinate / resolution) and only then
// checks that the key is inside the tree: for a finite coordinate beyond 2^31 voxels (1e9 m at
// 5 cm, a glitching mocap frame or a bad config) the conversion to int is undefined behaviour
// (UBSan: "2e+10 is outside the range of representable values of type 'int'",
// ReachabilityMapTest.ToleranceQueryMatchesBruteForce under tools/test --sanitize). The tree
// spans [-2^(depth-1), 2^(depth-1)) voxels on each axis, so a coordinate outside
// [-half, half) with half = resolution * 2^(depth-1) has no key; anything inside converts
// safely and octomap decides as before. NaN is outside too.
#pragma once

#include <octomap/OcTree.h>

namespace ikeer::filters {

inline bool OctreeKeyChecked(const octomap::OcTree& tree, double x, double y, double z,
                             octomap::OcTreeKey* key) {
  const double half = tree.getResolution() * static_cast<double>(1u << (tree.getTreeDepth() - 1));
  for (const double c : {x, y, z}) {
    if (!(c >= -half && c < half)) return false;
  }
  return tree.coordToKeyChecked(x, y, z, *key);
}

}  // namespace ikeer::filters
