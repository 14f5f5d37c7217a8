// Forward kinematics of a parsed BVH (io/bvh.h) to global joint frames in the robot's world W
// (Z up, X forward, Y left; metres), with the file's units and axes made explicit.
//
// BVH's rule, per frame, in the file's frame B and units:
//   local rotation   R_PJ = R_c1(a1) R_c2(a2) R_c3(a3)  for the joint's rotation channels in
//                    the order written (degrees; "Zrotation Yrotation Xrotation" is
//                    Rz Ry Rx), identity for a joint without rotation channels;
//   local position   t_PJ = OFFSET, except that each position channel present replaces its
//                    axis's component (the convention of the LAFAN1 / Holden loaders and of
//                    Blender; kAddToOffset adds it instead, for writers that store deltas);
//   global           R_BJ = R_BP R_PJ,   p_BJ = p_BP + R_BP (s t_PJ)   (a ROOT: R_BP = I, p_BP = 0)
// with s = unit_m (metres per file unit). Then the proper change of frame R_WB (det +1):
//   p_WJ = R_WB p_BJ,   R_WJ = R_WB R_BJ R_WBᵀ,
// the same relabelling of each joint's own axes as retarget/frame_conversion.h does for SMPL-X,
// so a joint at rest (all channels zero) has R_WJ = I. R_WB maps the file's up axis to +Z_W
// and its forward axis to +X_W; left = up × forward goes to +Y_W. It is never a mirror.
//
// Defaults: up +Y and forward +Z (the usual BVH convention, CMU's included; the subject's left
// is then +X), the same R_WB as SMPL-X's. For a Z-up file (up +Z) the default forward is -Y
// (Blender's front view), which again puts the subject's left at +X.
//
// Units: give `unit_m` (0.01 for centimetres, 1 for metres, 0.0254 for inches, or the file's
// own unit: CMU/cgspeed's is 0.0254 / 0.45 m), or leave it 0 and give `subject_height_m`: the
// scale is then the stated height over the rest pose's height (BvhRestHeight: the span of all
// joints and End Sites along the up axis, floor to head top; it omits the sole and scalp, so it
// reads a few centimetres short of a real body height).
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "io/bvh.h"
#include "io/joint_motion.h"

namespace ikeer::io {

// A signed coordinate axis of the file's frame.
enum class Axis { kPosX, kNegX, kPosY, kNegY, kPosZ, kNegZ };
// "x", "+x", "-x", ..., case-insensitive; Error naming `what` otherwise.
Axis ParseAxis(std::string_view text, const std::string& what);
Eigen::Vector3d AxisVector(Axis a);
// The default forward for an up axis: +Y -> +Z, +Z -> -Y (see above); others: a perpendicular
// axis such that left = up × forward is +X or, for up ±X, +Y.
Axis DefaultForward(Axis up);
// Metres per unit for "m", "cm", "mm", "in"/"inch"/"inches", "ft"/"feet"; Error otherwise.
double UnitMetres(std::string_view unit, const std::string& what);

enum class PositionChannels { kReplaceOffset, kAddToOffset };

struct BvhFkOptions {
  double unit_m = 0.0;            // metres per file unit; 0: derive from subject_height_m
  double subject_height_m = 0.0;  // used when unit_m is 0
  Axis up = Axis::kPosY;
  Axis forward = Axis::kPosZ;  // must be perpendicular to `up`
  PositionChannels position_channels = PositionChannels::kReplaceOffset;
};

// R_WB for a file whose `up` and `forward` axes are given; Error if they are not
// perpendicular.
Eigen::Matrix3d BvhToRobotRotation(Axis up, Axis forward);

// Height of the rest pose (all channels zero: offsets only) along `up`, in file units.
double BvhRestHeight(const BvhFile& bvh, Axis up);

// Metres per file unit that `options` imply for `bvh`; Error naming the option when neither
// unit_m nor subject_height_m is a positive finite number, or the rest pose has no height.
double BvhUnitScale(const BvhFile& bvh, const BvhFkOptions& options);

// Global frames of every joint (End Sites included) for every frame, in W, in metres, at
// bvh.fps(). Names and parents are the file's.
JointMotion BvhForwardKinematics(const BvhFile& bvh, const BvhFkOptions& options);

}  // namespace ikeer::io
