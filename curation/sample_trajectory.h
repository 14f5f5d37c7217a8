// A shard sample's robot motion read back as a RobotTrajectory: the inverse of the sample
// encoder's arrays (README, Shard samples: root_pos (T, 3), root_quat (T, 4) as x, y, z, w,
// dof (T, N), float32), for the readers that run the robot's FK on shards (`ikeer eval`,
// `ikeer view`) through one TrajectoryFk (retarget/trajectory_fk.h), as the stages do.
#pragma once

#include <cstdint>
#include <string>

#include "io/npy.h"
#include "retarget/robot_trajectory.h"

namespace ikeer::curation {

// Error "<where>: shape (...), expected (rows, cols)" unless `a` is a rows x cols matrix.
void CheckSampleShape(const io::NpyArray& a, int64_t rows, int64_t cols, const std::string& where);

// The trajectory of `T` frames at `fps` from a sample's three arrays (shapes checked, `where`
// naming the sample in errors); quaternions as stored (TrajectoryFk normalises them).
retarget::RobotTrajectory SampleTrajectory(const io::NpyArray& root_pos,
                                           const io::NpyArray& root_quat, const io::NpyArray& dof,
                                           int64_t T, int num_q, double fps,
                                           const std::string& where);

}  // namespace ikeer::curation
