// Talking-person motion for the demo corpus: a standing speaker whose beat gestures follow the
// speech's energy envelope, built directly as SMPL-X axis-angle poses on the neutral skeleton.
//
// What the motion contains and why:
//   * Posture: SMPL-X's rest pose is a T-pose (arms out along ±X), so the shoulders rotate the
//     arms down by ≈ 75° about the body's forward axis (+Z); elbows rest slightly flexed, the
//     knees bent ≈ 17°, feet a little toed out.
//   * Gestures: E_a (io/audio_features.h) at the motion frames, normalised to [0, 1], delayed by
//     GestureStyle::lag_s, drives an oscillating beat stroke of the shoulders, elbows and wrists
//     (joints 16–21) and the collars (13, 14): stroke amplitude and tempo grow with the energy,
//     and the hands rise into gesture space during speech and sink during pauses — so arm speed
//     follows the speech envelope. Head/neck nod at stressed syllables; the spine leans and
//     twists a little; the jaw opens with the energy.
//   * Weight shifts: the pelvis sways slowly sideways (with a matching roll) while both ankles
//     stay at fixed world targets: each leg is solved exactly (knee angle by bisection on the
//     hip–ankle distance, hip by the minimal rotation onto the target, ankle to keep the foot's
//     orientation), so there is no foot sliding.
//   * Floor: after the poses are built, human FK (retarget/human_fk.h) sets trans.y per frame so
//     that the lowest foot joint (7, 8, 10, 11) is at kDemoFloorHeight (demo_corpus.h).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "io/audio.h"
#include "io/smplx_motion.h"
#include "tools/ikeer/demo_corpus.h"
#include "tools/ikeer/demo_speech.h"

namespace ikeer::demo {

// Per-sequence gesture personality.
struct GestureStyle {
  double lag_s = 0.15;          // motion lags the audio energy by this much (0.10–0.20)
  bool right_handed = true;     // the dominant hand gestures more (80 % are right-handed)
  double beat_hz = 2.2;         // stroke tempo at medium energy (1.8–2.6)
  double amplitude = 1.0;       // overall gesture size (0.8–1.2)
  double sway_m = 0.035;        // lateral pelvis sway amplitude (0.025–0.045)
  double sway_period_s = 5.0;   // period of the weight shift (3.5–7)
  double toe_out_rad = 0.1;     // each foot turned outwards by this much (0.05–0.18)
  double x_m = 0.0, z_m = 0.0;  // where the speaker stands (SMPL-X X, Z; ±0.25)
};

// A random style within the ranges above (deterministic in the state of `rng`).
GestureStyle RandomGestureStyle(DemoRandom& rng);

struct DemoMotion {
  io::SmplxMotion motion;                 // fps 30, poses (T, 165), trans (T, 3), betas zeros (300)
  Eigen::MatrixXd expressions;            // (T, 100), small values (mouth follows the energy)
  double ncc_wrist_speed_vs_audio = 0.0;  // WristSpeedAudioNcc of the result
};

// The motion for `frames` frames of `speech` (whose audio may be longer). Deterministic in
// `seed`. Throws Error if frames < 3.
DemoMotion GenerateTalkingMotion(const SpeechTrack& speech, int frames, const GestureStyle& style,
                                 uint64_t seed);

// Sets trans.y per frame so that the lowest foot joint (ankles 7/8, feet 10/11, by human FK on
// the neutral skeleton) is at `floor_height` (SMPL-X Y = robot Z).
void PlaceOnFloor(io::SmplxMotion* motion, double floor_height);

// NCC (metrics.md) between the wrists' motion energy E_m(t) = ‖(m_{t+1} − m_{t−1}) / (2Δt)‖,
// m = both wrist positions (joints 20, 21, by FK), and the audio energy envelope E_a at the
// motion frames: both z-normalised, NCC = mean(z_m · z_a). 0 when either is constant.
double WristSpeedAudioNcc(const io::SmplxMotion& motion, const io::Audio& audio);

}  // namespace ikeer::demo
