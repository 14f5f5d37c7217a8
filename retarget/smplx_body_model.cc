#include "retarget/smplx_body_model.h"

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "io/error.h"
#include "io/npz.h"

namespace ikeer::retarget {
namespace {

// SMPL-X 2020: 300 shape directions ahead of the 100 expression ones.
constexpr int kShapeSpaceDim = 300;
// Older SMPL-X files: 10 shape directions, then 10 expression ones.
constexpr int kLegacyShapeDim = 10;

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

std::string ShapeString(const std::vector<int64_t>& shape) {
  std::ostringstream out;
  out << "(";
  for (size_t i = 0; i < shape.size(); ++i) out << (i ? ", " : "") << shape[i];
  out << (shape.size() == 1 ? ",)" : ")");
  return out.str();
}

const io::NpyArray& Require(const io::NpzFile& npz, const std::string& path,
                            const std::string& key) {
  if (!npz.Has(key)) {
    throw Error(path + ": SMPL-X body model is missing key '" + key + "'");
  }
  return npz.Get(key);
}

void CheckShape(const io::NpyArray& array, const std::string& path, const std::string& key,
                const std::vector<int64_t>& expected, const std::string& expected_text,
                const std::string& hint = "") {
  if (array.shape != expected) {
    throw Error(path + ": key '" + key + "' has shape " + ShapeString(array.shape) + ", expected " +
                expected_text + hint);
  }
}

void CheckKintree(const io::NpyArray& array, const std::string& path) {
  CheckShape(array, path, "kintree_table", {2, kSmplxNumJoints}, "(2, 55)");
  const std::vector<int64_t> table = array.ToInt64s(path + ": kintree_table");
  std::vector<int> seen(kSmplxNumJoints, 0);
  for (int i = 0; i < kSmplxNumJoints; ++i) {
    const int64_t parent_raw = table[i];
    const int64_t child = table[kSmplxNumJoints + i];
    if (child < 0 || child >= kSmplxNumJoints || seen[child]++) {
      throw Error(path +
                  ": key 'kintree_table' row 1 (joint ids) is not a permutation of 0..54 "
                  "(column " +
                  std::to_string(i) + " holds " + std::to_string(child) + ")");
    }
    // Real files mark the root as −1 or as uint32's 4294967295.
    const int64_t parent = (parent_raw < 0 || parent_raw == 4294967295LL) ? -1 : parent_raw;
    const int expected = SmplxParent(static_cast<int>(child));
    if (parent != expected) {
      throw Error(path + ": key 'kintree_table' gives joint " + std::to_string(child) + " (" +
                  std::string(SmplxJointName(static_cast<int>(child))) + ") the parent " +
                  std::to_string(parent_raw) + ", but the SMPL-X tree has " +
                  std::to_string(expected) +
                  (expected >= 0 ? " (" + std::string(SmplxJointName(expected)) + ")" : "") +
                  "; this is not an SMPL-X model");
    }
  }
}

// A model file carries members ikeer rightly refuses to parse (pickled dicts, float16, ...) next
// to the four it needs: read only those four.
io::NpzFile ReadModelArchive(const std::string& path) {
  try {
    return io::NpzFile::Read(path, {"v_template", "shapedirs", "J_regressor", "kintree_table"});
  } catch (const Error& e) {
    throw Error(std::string(e.what()) +
                " [SMPL-X body model: ikeer needs v_template, shapedirs, a dense J_regressor and "
                "kintree_table as plain numeric .npy members]");
  }
}

}  // namespace

SmplxBodyModel SmplxBodyModel::Load(const std::string& path) {
  const io::NpzFile npz = ReadModelArchive(path);
  const io::NpyArray& v_template = Require(npz, path, "v_template");
  const io::NpyArray& shapedirs = Require(npz, path, "shapedirs");
  const io::NpyArray& j_regressor = Require(npz, path, "J_regressor");
  const io::NpyArray& kintree = Require(npz, path, "kintree_table");

  if (v_template.ndim() != 2 || v_template.shape[1] != 3 || v_template.shape[0] < 1) {
    throw Error(path + ": key 'v_template' has shape " + ShapeString(v_template.shape) +
                ", expected (V, 3)");
  }
  const int64_t V = v_template.shape[0];
  const std::string V_text = "V = " + std::to_string(V) + " from v_template";
  if (shapedirs.ndim() != 3 || shapedirs.shape[0] != V || shapedirs.shape[1] != 3 ||
      shapedirs.shape[2] < 1) {
    throw Error(path + ": key 'shapedirs' has shape " + ShapeString(shapedirs.shape) +
                ", expected (V, 3, S) with " + V_text);
  }
  CheckShape(j_regressor, path, "J_regressor", {kSmplxNumJoints, V}, "(55, V) with " + V_text,
             "; J_regressor must be a dense array (convert a scipy sparse matrix with "
             ".toarray() before np.savez)");
  CheckKintree(kintree, path);

  SmplxBodyModel model;
  model.path_ = path;
  model.num_vertices_ = static_cast<int>(V);
  const int64_t S = shapedirs.shape[2];
  model.num_shapedirs_ = static_cast<int>(S);
  const int nb_max = static_cast<int>(S >= kShapeSpaceDim ? kShapeSpaceDim
                                                          : std::min<int64_t>(S, kLegacyShapeDim));

  const std::vector<double> vt = v_template.ToDoubles(path + ": v_template");
  const std::vector<double> jr = j_regressor.ToDoubles(path + ": J_regressor");
  const std::vector<double> sd = shapedirs.ToDoubles(path + ": shapedirs");
  const Eigen::Map<const RowMajor> J_regressor(jr.data(), kSmplxNumJoints, V);
  const Eigen::Map<const RowMajor> v_templ(vt.data(), V, 3);
  if (!J_regressor.allFinite()) throw Error(path + ": key 'J_regressor' has non-finite values");

  const RowMajor j_template = J_regressor * v_templ;  // 55 × 3
  model.j_shapedirs_.resize(kSmplxPoseSize, nb_max);
  for (int c = 0; c < 3; ++c) {
    model.j_template_(Eigen::seqN(c, kSmplxNumJoints, 3)) = j_template.col(c);
    // shapedirs[:, c, :nb_max], a (V × nb_max) view into the C-ordered (V, 3, S) data.
    const Eigen::Map<const RowMajor, 0, Eigen::OuterStride<>> dirs_c(sd.data() + c * S, V, nb_max,
                                                                     Eigen::OuterStride<>(3 * S));
    model.j_shapedirs_(Eigen::seqN(c, kSmplxNumJoints, 3), Eigen::all) = J_regressor * dirs_c;
  }
  if (!model.j_template_.allFinite() || !model.j_shapedirs_.allFinite()) {
    throw Error(path + ": keys 'v_template'/'shapedirs' hold non-finite values");
  }
  return model;
}

SmplxSkeleton::RestJoints SmplxBodyModel::RestJoints(const Eigen::VectorXd& betas) const {
  if (!betas.allFinite()) throw Error(path_ + ": betas are not finite");
  const int nb = std::min(static_cast<int>(betas.size()), num_shape_components());
  const Eigen::Matrix<double, kSmplxPoseSize, 1> J =
      j_template_ + j_shapedirs_.leftCols(nb) * betas.head(nb);
  SmplxSkeleton::RestJoints joints;
  for (int j = 0; j < kSmplxNumJoints; ++j) joints[j] = J.segment<3>(3 * j);
  return joints;
}

SmplxSkeleton SmplxBodyModel::RestSkeleton(const Eigen::VectorXd& betas) const {
  const int nb = std::min(static_cast<int>(betas.size()), num_shape_components());
  return SmplxSkeleton(RestJoints(betas), path_ + " (" + std::to_string(nb) + " betas)");
}

SmplxSkeleton SkeletonForMotion(const io::SmplxMotion& motion, const SmplxBodyModel* model) {
  return model != nullptr ? model->RestSkeleton(motion.betas) : SmplxSkeleton::Neutral();
}

}  // namespace ikeer::retarget
