// The viewer's data side (curation/view): STL reading (binary vs ASCII by size), mesh
// simplification, base64 and the PCM WAV the page plays, and the G1's STL folder mapped onto
// the project's URDF links.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>

#include "common/test_util.h"
#include "curation/view/stl_mesh.h"
#include "curation/view/view_data.h"
#include "curation/view/view_page.h"
#include "io/audio.h"
#include "io/error.h"
#include "retarget/keypoint_map.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::curation::view {
namespace {

using ikeer::testing::ErrorOf;

namespace fs = std::filesystem;
using ikeer::testing::SharedDir;
using ikeer::testing::SourceDir;
using ::testing::HasSubstr;

// A binary STL of `tris` (9 floats each) whose 80-byte header starts with "solid", as
// Unitree's files do.
std::string BinaryStl(const std::vector<std::array<float, 9>>& tris) {
  std::string s(80, ' ');
  std::memcpy(s.data(), "solid binary-but-says-solid", 27);
  const uint32_t n = static_cast<uint32_t>(tris.size());
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : tris) {
    const float normal[3] = {0, 0, 1};
    s.append(reinterpret_cast<const char*>(normal), 12);
    s.append(reinterpret_cast<const char*>(t.data()), 36);
    s.append(2, '\0');
  }
  return s;
}

TEST(StlMeshTest, BinaryIsDecidedBySizeEvenWhenTheHeaderSaysSolid) {
  // Two triangles sharing an edge: 6 corners, 4 distinct vertices after welding.
  const std::string stl = BinaryStl({{0, 0, 0, 1, 0, 0, 0, 1, 0}, {1, 0, 0, 1, 1, 0, 0, 1, 0}});
  ASSERT_EQ(stl.size(), 84u + 2 * 50u);
  const TriangleMesh m = ParseStl(stl, "two.stl");
  EXPECT_EQ(m.num_triangles(), 2);
  EXPECT_EQ(m.num_vertices(), 4);
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2}));
  EXPECT_FLOAT_EQ(m.positions[3 * 3 + 0], 1.0f);  // vertex 3 = (1, 1, 0)
  EXPECT_FLOAT_EQ(m.positions[3 * 3 + 1], 1.0f);
}

TEST(StlMeshTest, AsciiParsesAndMalformedFilesNameTheProblem) {
  const std::string ascii =
      "solid tri\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
      "   vertex 0 1 0e0\n  endloop\n endfacet\nendsolid tri\n";
  const TriangleMesh m = ParseStl(ascii, "tri.stl");
  EXPECT_EQ(m.num_triangles(), 1);
  EXPECT_EQ(m.num_vertices(), 3);
  EXPECT_THAT(ErrorOf([] { ParseStl("", "empty.stl"); }), HasSubstr("empty.stl: empty"));
  // A binary file cut short is neither binary (wrong size) nor ASCII.
  std::string cut = BinaryStl({{0, 0, 0, 1, 0, 0, 0, 1, 0}});
  cut.resize(cut.size() - 7);
  cut.replace(0, 5, "xxxxx");
  EXPECT_THAT(ErrorOf([&] { ParseStl(cut, "cut.stl"); }), HasSubstr("cut.stl: neither a binary"));
  EXPECT_THAT(
      ErrorOf([] { ParseStl("solid x\nfacet normal 0 0 1 outer loop vertex 0 0 zz", "bad.stl"); }),
      HasSubstr("bad.stl: facet 0"));
  EXPECT_THAT(ErrorOf([] { ReadStl("/nonexistent/a.stl"); }), HasSubstr("/nonexistent/a.stl"));
}

TEST(StlMeshTest, VertexClusteringKeepsTheShapeWithFewerTriangles) {
  // A UV sphere of radius 0.1 m with 0.5° steps: many tiny triangles.
  std::vector<std::array<float, 9>> tris;
  const int nu = 120, nv = 60;
  auto p = [](int i, int j, int nu_, int nv_) {
    const double u = 2 * M_PI * i / nu_, v = M_PI * j / nv_;
    return std::array<float, 3>{static_cast<float>(0.1 * std::sin(v) * std::cos(u)),
                                static_cast<float>(0.1 * std::sin(v) * std::sin(u)),
                                static_cast<float>(0.1 * std::cos(v))};
  };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const auto a = p(i, j, nu, nv), b = p(i + 1, j, nu, nv), c = p(i + 1, j + 1, nu, nv),
                 d = p(i, j + 1, nu, nv);
      tris.push_back({a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]});
      tris.push_back({a[0], a[1], a[2], c[0], c[1], c[2], d[0], d[1], d[2]});
    }
  }
  const TriangleMesh full = ParseStl(BinaryStl(tris), "sphere.stl");
  const TriangleMesh small = ClusterVertices(full, 0.01);
  EXPECT_LT(small.num_triangles(), full.num_triangles() / 4);
  EXPECT_GT(small.num_triangles(), 100);
  // Every simplified vertex stays near the sphere (mean of points within one 1 cm cell).
  for (int64_t v = 0; v < small.num_vertices(); ++v) {
    const float* q = &small.positions[3 * v];
    const double r = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    EXPECT_NEAR(r, 0.1, 0.01 * std::sqrt(3.0));
  }
  for (const uint32_t i : small.indices) EXPECT_LT(i, small.num_vertices());
  EXPECT_EQ(ClusterVertices(full, 0).num_triangles(), full.num_triangles());
}

TEST(ViewPageTest, Base64MatchesRfc4648Vectors) {
  for (const auto& [in, out] :
       std::vector<std::pair<std::string, std::string>>{{"", ""},
                                                        {"f", "Zg=="},
                                                        {"fo", "Zm8="},
                                                        {"foo", "Zm9v"},
                                                        {"foob", "Zm9vYg=="},
                                                        {"fooba", "Zm9vYmE="},
                                                        {"foobar", "Zm9vYmFy"}}) {
    EXPECT_EQ(Base64(in.data(), in.size()), out) << in;
  }
}

TEST(ViewDataTest, Pcm16WavIsReadBackByLibsndfile) {
  std::vector<float> samples(16000 + 37);
  for (size_t i = 0; i < samples.size(); ++i) samples[i] = 0.8f * std::sin(0.01f * i);
  const std::string wav = EncodeWavPcm16(samples, 16000);
  const io::Audio audio = io::DecodeAudio(wav, "pcm16.wav", 0);
  EXPECT_EQ(audio.sample_rate, 16000);
  ASSERT_EQ(audio.samples.size(), samples.size());
  for (size_t i = 0; i < samples.size(); ++i)
    EXPECT_NEAR(audio.samples[i], samples[i], 1.0 / 32000);
}

TEST(ViewDataTest, G1MeshFolderMapsOntoTheProjectsLinks) {
  const fs::path meshes = SharedDir() / "robots" / "unitree_g1" / "meshes";
  if (!fs::is_directory(meshes)) GTEST_SKIP() << "no " << meshes;
  const retarget::RobotDescription g1 = retarget::LoadRobotDescription(
      SourceDir() / "configs" / "robots" / "unitree_g1_29dof" / "robot.yaml");
  const ViewRobot robot = RobotFromMeshes(g1.model, meshes);
  int stl_files = 0;
  for (const auto& e : fs::directory_iterator(meshes)) stl_files += e.path().extension() == ".STL";
  EXPECT_EQ(static_cast<int>(robot.parts.size()), stl_files);  // every file found its link
  auto has = [&](const std::string& file, const std::string& link) {
    for (const ViewRobot::Part& p : robot.parts) {
      if (robot.mesh_files[p.mesh] == file) return robot.links[p.link] == link;
    }
    return false;
  };
  EXPECT_TRUE(has("torso_link_rev_1_0.STL", "torso_link"));
  EXPECT_TRUE(has("pelvis.STL", "pelvis"));
  EXPECT_TRUE(has("pelvis_contour_link.STL", "pelvis_contour_link"));
  EXPECT_TRUE(has("head_link.STL", "head_link"));  // binary although it starts with "solid"
  ASSERT_GE(robot.marker_pelvis.link, 0);
  EXPECT_EQ(robot.links[robot.marker_pelvis.link], "pelvis");  // the root link until a map says
  EXPECT_EQ(robot.marker_left_hand.link, -1);                  // no map, no hand markers
  // head_link.STL: 932784 bytes = 84 + 50 x 18654 triangles.
  const TriangleMesh head = ReadStl(meshes / "head_link.STL");
  EXPECT_EQ(head.num_triangles(), (932784 - 84) / 50);
  EXPECT_THAT(ErrorOf([&] { RobotFromMeshes(g1.model, SourceDir() / "configs"); }),
              HasSubstr("no STL file named after a link"));
}

// The markers sit where each robot's keypoint map tracks the human pelvis and wrists: for the
// H1, which has no wrists, the end of the forearm (robot.yaml's hand_center point, 0.17 m along
// the elbow link), for the G1 and T1 their wrist links. Checked against the model's own FK of
// those points at a random configuration (the marker is a link pose and an offset).
TEST(ViewDataTest, MarkersAreWhereTheKeypointMapTracksThePelvisAndWrists) {
  struct Case {
    const char* robot;
    const char* map;
    const char* left_link;   // the body link carrying the left-wrist keypoint's point
    const char* left_point;  // what the map names (a URDF link or a robot.yaml point)
    const char* right_point;
  };
  for (const Case& c : {Case{"unitree_h1", "h1_smplx.yaml", "left_elbow_link", "left_hand_center",
                             "right_hand_center"},
                        Case{"unitree_g1_29dof", "g1_smplx.yaml", "left_wrist_yaw_link",
                             "left_wrist_yaw_link", "right_wrist_yaw_link"},
                        Case{"booster_t1", "t1_smplx.yaml", "AL6", "AL6", "AR6"}}) {
    SCOPED_TRACE(c.robot);
    const retarget::RobotDescription robot =
        retarget::LoadRobotDescription(SourceDir() / "configs" / "robots" / c.robot / "robot.yaml");
    const retarget::RobotModel& model = robot.model;
    const retarget::KeypointMap map =
        retarget::KeypointMap::Load(SourceDir() / "configs" / "keypoint_maps" / c.map, robot);
    ViewRobot view = RobotFromCapsules(model, {}, "none");
    AddKeypointMarkers(model, map, &view);
    ASSERT_GE(view.marker_left_hand.link, 0);
    ASSERT_GE(view.marker_right_hand.link, 0);
    EXPECT_EQ(view.links[view.marker_left_hand.link], c.left_link);

    std::srand(11);
    const Eigen::VectorXd q = Eigen::VectorXd::Random(model.num_q());
    const Eigen::Vector3d p_WR(0.3, -0.2, 0.9);
    const Eigen::Matrix3d R_WR =
        Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 0.3, 1).normalized()).toRotationMatrix();
    retarget::RobotData<double> data(model);
    retarget::ForwardKinematics(model, p_WR, R_WR, q, &data);
    const auto marker_W = [&](const ViewRobot::Marker& m) -> Eigen::Vector3d {
      const retarget::Pose<double> X_WF =
          retarget::FramePose(model, data, view.frames[static_cast<size_t>(m.link)]);
      return X_WF.p + X_WF.R * m.p_FM.cast<double>();
    };
    const auto named_W = [&](const std::string& name) -> Eigen::Vector3d {
      if (model.HasPoint(name)) return data.p_WP[model.PointIndex(name)];
      return retarget::FramePose(model, data, model.FrameIndex(name)).p;
    };
    EXPECT_LT((marker_W(view.marker_left_hand) - named_W(c.left_point)).norm(), 1e-6);
    const retarget::Keypoint& root = map.keypoint(map.root());
    EXPECT_LT((marker_W(view.marker_pelvis) - named_W(root.robot)).norm(), 1e-6);
    EXPECT_LT((marker_W(view.marker_right_hand) - named_W(c.right_point)).norm(), 1e-6);
  }
}

}  // namespace
}  // namespace ikeer::curation::view
