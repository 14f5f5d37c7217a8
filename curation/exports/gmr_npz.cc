#include "curation/exports/gmr_npz.h"

#include "curation/exports/gmr_arrays.h"
#include "io/npy.h"
#include "io/npz.h"
#include "retarget/robot_description.h"
#include "retarget/robot_model.h"
#include "retarget/robot_trajectory.h"

namespace ikeer::curation {

std::string EncodeGmrNpz(const retarget::RobotTrajectory& r, int begin, int end,
                         const retarget::RobotDescription& description) {
  const retarget::RobotModel& model = description.model;
  const int T = end - begin;
  const int B = model.num_bodies();
  const int nq = static_cast<int>(r.q.cols());
  std::vector<int> joints(static_cast<size_t>(nq)), body_index(static_cast<size_t>(B));
  for (int j = 0; j < nq; ++j) joints[j] = j;
  for (int b = 0; b < B; ++b) body_index[b] = b;
  const GmrArrays g = ComputeGmrArrays(r, begin, end, model, joints, body_index);
  std::vector<std::string> bodies;
  for (const auto& body : model.bodies()) bodies.push_back(body.link);
  std::vector<std::pair<std::string, io::NpyArray>> arrays;
  arrays.emplace_back("fps", io::NpyArray::ScalarFloat64(r.fps));
  arrays.emplace_back("root_pos", io::NpyArray::FromDoubles({T, 3}, g.root_pos));
  arrays.emplace_back("root_rot", io::NpyArray::FromDoubles({T, 4}, g.root_rot));
  arrays.emplace_back("dof_pos", io::NpyArray::FromDoubles({T, nq}, g.dof_pos));
  arrays.emplace_back(
      "dof_names", io::NpyArray::FromStrings({static_cast<int64_t>(description.joint_names.size())},
                                             description.joint_names));
  arrays.emplace_back("link_body_list",
                      io::NpyArray::FromStrings({static_cast<int64_t>(bodies.size())}, bodies));
  arrays.emplace_back("local_body_pos", io::NpyArray::FromDoubles({T, B, 3}, g.local_body_pos));
  return io::SerializeNpz(arrays, io::NpzCompression::kStored);
}

}  // namespace ikeer::curation
