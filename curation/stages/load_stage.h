// Stage `load`: decodes one corpus entry into the record — motion, aligned audio, audio features.
//
// Reads the motion `.npz` (content hash, BEAT2 keys/dtypes/shapes checked), the speech `.wav`
// (16 kHz mono; resampled/downmixed otherwise), cuts the audio span of the motion's frames
// (frame i <-> sample i·16000/fps, exactly; zero-padded where the audio is shorter) and computes
// the 80-bin log-mel spectrogram and the energy envelope E_a at the motion's frame times.
// An unreadable motion file fails the sequence (reason `unreadable_motion`); inconsistent arrays
// drop it (`shape_mismatch`); missing or unreadable audio is recorded (`has_audio` false) for
// the plausibility filter to judge, or drops the sequence when `missing_audio: drop`.
#pragma once

#include "curation/core/stage.h"

namespace ikeer::curation {

StageInfo LoadStageInfo();

}  // namespace ikeer::curation
