// The per-sequence products: the members of the Sequence record (sequence.h) that stages make
// and read, by name. A stage declares the ones it needs and makes (StageInfo::needs_products /
// makes_products); the job loader checks, before any work, that every need is made by a stage
// that runs earlier, and says which stages make it.
#pragma once

#include <string>

namespace ikeer::curation {

inline constexpr char kProductMotion[] = "motion";          // seq.motion (load)
inline constexpr char kProductAudio[] = "audio";            // seq.audio, log_mel, audio_energy
inline constexpr char kProductHuman[] = "human";            // seq.human (human_fk)
inline constexpr char kProductRetarget[] = "retarget";      // seq.retarget (retarget_targets)
inline constexpr char kProductTrajectory[] = "trajectory";  // seq.robot (ik_init, ikeer_refine)

// One line on what a product is, for messages ("" for a name this list does not know).
std::string ProductDescription(const std::string& product);

}  // namespace ikeer::curation
