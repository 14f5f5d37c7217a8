// A user-supplied SMPL-X body model file, reduced to what human FK needs: the subject's rest
// joints as a function of the shape coefficients (betas).
//
//   J(β) = J_regressor · (v_template + shapedirs[:, :, :nb] · β[:nb])
//
// The model is linear in β, so both products with J_regressor are taken once at load
// (J_regressor·v_template: 55×3, J_regressor·shapedirs: 55×3×nb_max) and a sequence's joints
// cost one (165 × nb) matrix-vector product. The mesh itself is not kept.
//
// File layout (`SMPLX_NEUTRAL_2020.npz` and friends, dense arrays only):
//   v_template (V, 3), shapedirs (V, 3, S), J_regressor (55, V) dense, kintree_table (2, 55)
//   whose parents must be SMPL-X's (row 0 parents, root −1 or 2³²−1; row 1 the joint ids).
// The model is licensed restrictively: users download it themselves; ikeer never ships it.
//
// Number of shape components: SMPL-X 2020 stores S = 400 = 300 shape + 100 expression, so
// nb_max = 300 when S ≥ 300. Older SMPL-X files store 10 shape + 10 expression (S = 20); as the
// reference `smplx` package does, a file with S < 300 is read as having min(S, 10) shape
// components, so expression directions are never mistaken for shape ones.
//
// Immutable after Load; RestJoints may be called from many threads at once.
#pragma once

#include <Eigen/Core>
#include <string>

#include "io/smplx_motion.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::retarget {

class SmplxBodyModel {
 public:
  // Reads and checks the model. Errors name the file and the key at fault (missing key, wrong
  // shape, non-dense J_regressor, a kintree_table that is not SMPL-X's tree).
  static SmplxBodyModel Load(const std::string& path);

  // nb = min(betas.size(), num_shape_components()); extra betas are ignored, missing ones are 0.
  SmplxSkeleton::RestJoints RestJoints(const Eigen::VectorXd& betas) const;
  SmplxSkeleton RestSkeleton(const Eigen::VectorXd& betas) const;

  const std::string& path() const { return path_; }
  int num_vertices() const { return num_vertices_; }
  // S as stored in shapedirs (shape + expression directions).
  int num_shapedirs() const { return num_shapedirs_; }
  // nb_max: how many betas this model can use (300 for SMPL-X 2020).
  int num_shape_components() const { return static_cast<int>(j_shapedirs_.cols()); }

 private:
  SmplxBodyModel() = default;

  std::string path_;
  int num_vertices_ = 0;
  int num_shapedirs_ = 0;
  // Row 3·j + c is coordinate c of joint j (SMPL-X model frame).
  Eigen::Matrix<double, kSmplxPoseSize, 1> j_template_;
  Eigen::Matrix<double, kSmplxPoseSize, Eigen::Dynamic> j_shapedirs_;
};

// The skeleton to run a sequence's FK on: the body model's for the sequence's betas when a
// model is given, otherwise the neutral mean-shape fallback.
SmplxSkeleton SkeletonForMotion(const io::SmplxMotion& motion, const SmplxBodyModel* model);

}  // namespace ikeer::retarget
