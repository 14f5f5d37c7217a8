#include "retarget/keypoint_tasks.h"

namespace ikeer::retarget {

std::vector<IkTask> IkTasksFromMap(const KeypointMap& map, const std::string& stage,
                                   double position_scale, double rotation_scale) {
  const std::vector<KeypointWeights> w = map.Weights(stage);
  std::vector<IkTask> tasks;
  for (int k = 0; k < map.num_keypoints(); ++k) {
    const Keypoint& kp = map.keypoint(k);
    IkTask task;
    task.name = kp.name;
    task.body = kp.body;
    task.p_BP = kp.p_BP;
    task.frame = kp.rotation_frame;
    task.position_weight = position_scale * w[static_cast<size_t>(k)].position;
    task.rotation_weight = rotation_scale * w[static_cast<size_t>(k)].rotation;
    tasks.push_back(task);
  }
  return tasks;
}

}  // namespace ikeer::retarget
