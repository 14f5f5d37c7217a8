// SmplxBodyModel: rest joints from a user-supplied SMPL-X model file and a sequence's betas.
// Fixtures are tiny synthetic models in the real layout, written by numpy (np.savez); the
// oracle is numpy's own J_regressor @ v_template and einsum over shapedirs.
#include "retarget/smplx_body_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"
#include "retarget/human_fk.h"

namespace ikeer::retarget {
namespace {

using ::testing::HasSubstr;

// Writes the models and the oracle joints into argv[1]. Parents are typed from
// smplx_skeleton.csv (not taken from the code under test).
constexpr char kMakeModels[] = R"PY(
import os, sys
import numpy as np

out = sys.argv[1]
parents = [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 15, 15, 15,
           20, 25, 26, 20, 28, 29, 20, 31, 32, 20, 34, 35, 20, 37, 38,
           21, 40, 41, 21, 43, 44, 21, 46, 47, 21, 49, 50, 21, 52, 53]
assert len(parents) == 55
rng = np.random.default_rng(20240607)
V = 200

def regressor():
    # Each joint averages a few vertices, rows summing to 1 (as the real one's do).
    jr = np.zeros((55, V))
    for j in range(55):
        idx = rng.choice(V, size=8, replace=False)
        w = rng.random(8) + 0.1
        jr[j, idx] = w / w.sum()
    return jr

def kintree(root=-1):
    kt = np.array([parents, list(range(55))], dtype=np.int64)
    kt[0, 0] = root
    return kt

def save(name, **arrays):
    np.savez(os.path.join(out, name), **arrays)

def write(name, a):
    np.savetxt(os.path.join(out, name), np.asarray(a).reshape(-1), fmt='%.17g')

def joints(vt, sd, jr, betas):
    nb = len(betas)
    return jr @ vt + np.einsum('jv,vcs,s->jc', jr, sd[:, :, :nb], betas)

# SMPL-X 2020 layout: S = 400 (300 shape + 100 expression), root parent stored as uint32 -1.
vt = rng.normal(0.0, 0.3, (V, 3))
sd = rng.normal(0.0, 0.01, (V, 3, 400))
jr = regressor()
save('model.npz', v_template=vt, shapedirs=sd, J_regressor=jr,
     kintree_table=kintree(4294967295), f=rng.integers(0, V, (50, 3)).astype(np.int32))
betas300 = rng.normal(0.0, 1.0, 300)
write('betas300.txt', betas300)
write('J_zero.txt', jr @ vt)
write('J_300.txt', joints(vt, sd, jr, betas300))
write('J_5.txt', joints(vt, sd, jr, betas300[:5]))

# float32 storage (as BEAT2's own arrays are) must work the same.
save('model_f4.npz', v_template=vt.astype(np.float32), shapedirs=sd.astype(np.float32),
     J_regressor=jr.astype(np.float32), kintree_table=kintree())
write('J_300_f4.txt', joints(vt.astype(np.float32).astype(np.float64),
                             sd.astype(np.float32).astype(np.float64),
                             jr.astype(np.float32).astype(np.float64), betas300))

# Legacy layout: S = 20 = 10 shape + 10 expression; only the first 10 betas are shape.
sd20 = rng.normal(0.0, 0.01, (V, 3, 20))
save('legacy.npz', v_template=vt, shapedirs=sd20, J_regressor=jr, kintree_table=kintree())
write('J_legacy.txt', joints(vt, sd20, jr, betas300[:10]))

# Broken models.
bad = kintree(); bad[0, 18] = 15  # left_elbow hung off the head
save('bad_tree.npz', v_template=vt, shapedirs=sd, J_regressor=jr, kintree_table=bad)
save('no_regressor.npz', v_template=vt, shapedirs=sd, kintree_table=kintree())
save('transposed_regressor.npz', v_template=vt, shapedirs=sd,
     J_regressor=np.ascontiguousarray(jr.T), kintree_table=kintree())
save('flat_shapedirs.npz', v_template=vt, shapedirs=sd.reshape(V * 3, 400), J_regressor=jr,
     kintree_table=kintree())
# What np.savez makes of a scipy sparse matrix (or any Python object): a pickled object array.
save('pickled_regressor.npz', v_template=vt, shapedirs=sd,
     J_regressor=np.array({'data': [1.0]}, dtype=object), kintree_table=kintree())
print('ok')
)PY";

class SmplxBodyModelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::ScratchDir("smplx_body_model");
    const testing::CommandResult r = testing::RunPython(kMakeModels, dir_->path().string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }

  static std::vector<double> ReadValues(const std::string& name) {
    std::ifstream in(Path(name));
    std::vector<double> values;
    double v;
    while (in >> v) values.push_back(v);
    return values;
  }

  static Eigen::VectorXd ReadVector(const std::string& name) {
    const std::vector<double> v = ReadValues(name);
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  }

  // Largest |difference| between joints and a (55, 3) row-major oracle file.
  static double MaxDiff(const SmplxSkeleton::RestJoints& J, const std::string& oracle) {
    const std::vector<double> expected = ReadValues(oracle);
    EXPECT_EQ(expected.size(), 165u) << oracle;
    if (expected.size() != 165u) return 1e9;
    double worst = 0;
    for (int j = 0; j < 55; ++j) {
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(J[j](c) - expected[3 * j + c]));
    }
    return worst;
  }

  static std::string LoadError(const std::string& name) {
    try {
      SmplxBodyModel::Load(Path(name));
    } catch (const Error& e) {
      return e.what();
    }
    return "(no error)";
  }

  static testing::ScratchDir* dir_;
};

testing::ScratchDir* SmplxBodyModelTest::dir_ = nullptr;

TEST_F(SmplxBodyModelTest, ZeroBetasGiveTheRegressedTemplate) {
  const SmplxBodyModel model = SmplxBodyModel::Load(Path("model.npz"));
  EXPECT_EQ(model.num_vertices(), 200);
  EXPECT_EQ(model.num_shapedirs(), 400);
  EXPECT_EQ(model.num_shape_components(), 300);  // the 100 expression directions are not shape
  EXPECT_LT(MaxDiff(model.RestJoints(Eigen::VectorXd::Zero(300)), "J_zero.txt"), 1e-14);
  EXPECT_LT(MaxDiff(model.RestJoints(Eigen::VectorXd()), "J_zero.txt"), 1e-14);
}

TEST_F(SmplxBodyModelTest, BetasMatchNumpyEinsum) {
  const SmplxBodyModel model = SmplxBodyModel::Load(Path("model.npz"));
  const Eigen::VectorXd betas = ReadVector("betas300.txt");
  ASSERT_EQ(betas.size(), 300);
  EXPECT_LT(MaxDiff(model.RestJoints(betas), "J_300.txt"), 1e-13);
  // Fewer betas: only those are used (the rest count as 0).
  EXPECT_LT(MaxDiff(model.RestJoints(betas.head(5)), "J_5.txt"), 1e-13);
  // More than 300 (e.g. shape + expression concatenated): the extra ones are ignored.
  Eigen::VectorXd longer(420);
  longer << betas, Eigen::VectorXd::Constant(120, 5.0);
  EXPECT_LT(MaxDiff(model.RestJoints(longer), "J_300.txt"), 1e-13);
  // The skeleton carries the joints and says where they came from.
  const SmplxSkeleton sk = model.RestSkeleton(betas);
  EXPECT_THAT(sk.source(), HasSubstr("model.npz"));
  EXPECT_THAT(sk.source(), HasSubstr("300 betas"));
  const std::vector<double> expected = ReadValues("J_300.txt");
  EXPECT_NEAR(sk.bone_length(20),
              (Eigen::Vector3d(expected[60], expected[61], expected[62]) -
               Eigen::Vector3d(expected[54], expected[55], expected[56]))
                  .norm(),
              1e-13);
  Eigen::VectorXd nan_betas = betas;
  nan_betas(3) = std::nan("");
  EXPECT_THROW(model.RestJoints(nan_betas), Error);
}

TEST_F(SmplxBodyModelTest, Float32ModelAndLegacyTenShapeLayout) {
  const Eigen::VectorXd betas = ReadVector("betas300.txt");
  const SmplxBodyModel f4 = SmplxBodyModel::Load(Path("model_f4.npz"));
  EXPECT_LT(MaxDiff(f4.RestJoints(betas), "J_300_f4.txt"), 1e-12);
  const SmplxBodyModel legacy = SmplxBodyModel::Load(Path("legacy.npz"));
  EXPECT_EQ(legacy.num_shapedirs(), 20);
  EXPECT_EQ(legacy.num_shape_components(), 10);
  EXPECT_LT(MaxDiff(legacy.RestJoints(betas.head(16)), "J_legacy.txt"), 1e-13);
}

TEST_F(SmplxBodyModelTest, SkeletonForMotionAndFkUseTheModel) {
  const SmplxBodyModel model = SmplxBodyModel::Load(Path("model.npz"));
  io::SmplxMotion motion;
  motion.poses = Eigen::MatrixXd::Zero(2, 165);
  motion.trans = Eigen::MatrixXd::Zero(2, 3);
  motion.betas = ReadVector("betas300.txt");
  const SmplxSkeleton neutral = SkeletonForMotion(motion, nullptr);
  EXPECT_EQ(neutral.rest_position(20), SmplxSkeleton::Neutral().rest_position(20));
  const SmplxSkeleton subject = SkeletonForMotion(motion, &model);
  EXPECT_LT(MaxDiff(subject.rest_positions(), "J_300.txt"), 1e-13);
  const HumanKeypoints kp = ComputeHumanKeypoints(motion, subject);
  const std::vector<double> J = ReadValues("J_300.txt");
  // Zero pose: the subject's rest joints, in the robot frame (x, y, z) = (z, x, y).
  for (int j : {0, 20, 54}) {
    EXPECT_NEAR(kp.position(1, j).x(), J[3 * j + 2], 1e-13);
    EXPECT_NEAR(kp.position(1, j).y(), J[3 * j + 0], 1e-13);
    EXPECT_NEAR(kp.position(1, j).z(), J[3 * j + 1], 1e-13);
  }
  EXPECT_EQ(kp.skeleton().bone_length(18), subject.bone_length(18));
}

TEST_F(SmplxBodyModelTest, BrokenModelsNameTheFileAndKey) {
  std::string e = LoadError("bad_tree.npz");
  EXPECT_THAT(e, HasSubstr("bad_tree.npz"));
  EXPECT_THAT(e, HasSubstr("kintree_table"));
  EXPECT_THAT(e, HasSubstr("left_elbow"));

  e = LoadError("no_regressor.npz");
  EXPECT_THAT(e, HasSubstr("no_regressor.npz"));
  EXPECT_THAT(e, HasSubstr("J_regressor"));

  e = LoadError("transposed_regressor.npz");
  EXPECT_THAT(e, HasSubstr("transposed_regressor.npz"));
  EXPECT_THAT(e, HasSubstr("J_regressor"));
  EXPECT_THAT(e, HasSubstr("(200, 55)"));
  EXPECT_THAT(e, HasSubstr("dense"));

  e = LoadError("flat_shapedirs.npz");
  EXPECT_THAT(e, HasSubstr("flat_shapedirs.npz"));
  EXPECT_THAT(e, HasSubstr("shapedirs"));

  e = LoadError("pickled_regressor.npz");
  EXPECT_THAT(e, HasSubstr("pickled_regressor.npz"));
  EXPECT_THAT(e, HasSubstr("J_regressor"));
  EXPECT_THAT(e, HasSubstr("dense"));

  e = LoadError("does_not_exist.npz");
  EXPECT_THAT(e, HasSubstr("does_not_exist.npz"));
}

}  // namespace
}  // namespace ikeer::retarget
