#include "curation/exports/gmr_pickle.h"

#include <cmath>

#include "curation/exports/gmr_arrays.h"
#include "curation/exports/python_pickle.h"
#include "retarget/robot_description.h"
#include "retarget/robot_trajectory.h"

namespace ikeer::curation {

std::string EncodeGmrPickle(const retarget::RobotTrajectory& r, int begin, int end,
                            const retarget::RobotDescription& description,
                            const ModelOrder& order) {
  const retarget::RobotModel& model = description.model;
  const int T = end - begin;
  const int n = static_cast<int>(order.joints.size());
  const int B = static_cast<int>(order.bodies.size());
  const GmrArrays g = ComputeGmrArrays(r, begin, end, model, order.joints, order.bodies);

  PickleWriter w;
  w.BeginDict();
  w.Str("fps");
  if (r.fps == std::floor(r.fps) && std::abs(r.fps) < 1e9) {
    w.Int(static_cast<int64_t>(r.fps));  // GMR writes an int
  } else {
    w.Float(r.fps);
  }
  w.Str("root_pos");
  w.Float64Array({T, 3}, g.root_pos);
  w.Str("root_rot");
  w.Float64Array({T, 4}, g.root_rot);
  w.Str("dof_pos");
  w.Float64Array({T, n}, g.dof_pos);
  w.Str("local_body_pos");
  w.Float64Array({T, B, 3}, g.local_body_pos);
  w.Str("link_body_list");
  w.StrList(order.body_names);
  w.EndDict();
  return w.Finish();
}

}  // namespace ikeer::curation
