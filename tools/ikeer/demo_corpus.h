// The built-in demo corpus (`ikeer make-demo-corpus`): a small, synthetic, BEAT2-layout folder
// of talking people — speech-like audio, co-speech gestures driven by the audio's energy, and a
// known fraction of deliberately broken sequences with the truth written down — so the whole
// curation pipeline can be run, demonstrated and tested without the real (licensed) corpus.
//
// What is written under OUT (a BEAT2 language folder, ../shared/reference/beat2.md):
//   smplxflame_30/<id>.npz   members, in this order, exactly as np.savez writes them (stored):
//                              betas <f4 (300,)   all zero (see "Body" below)
//                              poses <f4 (T, 165) 55 joints × axis-angle, SMPL-X order
//                              expressions <f8 (T, 100)
//                              trans <f8 (T, 3)   metres, SMPL-X world frame (Y up, faces +Z)
//                              model <U9 () 'smplx2020', gender <U7 () 'neutral',
//                              mocap_frame_rate <i4 () 30
//   wave16k/<id>.wav         32-bit float, 16 kHz, mono (format tag 3; io/audio.h)
//   train_test_split.csv     header `id,type`, one row per sequence, type train / val / test
//   defects.json             the truth: one entry per sequence (format below)
//
// Ids follow BEAT2's `{speakerId}_{name}_{type}_{start}_{end}` with real English BEAT2 speaker
// ids/names (1_wayne … 9_miranda), type 0 (speech) and start == end spread over the emotion
// ranges (1–64 neutral, 65–72 happiness, …). The voices are invented per speaker (F0, formant
// scale, speaking rate); they make no claim about the real people.
//
// Conventions a consumer (the filter stages, their tests) can rely on:
//   * Frame rate 30 fps; T = round(seconds · 30). Clean audio is 0.2–0.6 s longer than the
//     motion, like BEAT2.
//   * Body: poses are built on the neutral mean-shape skeleton (SmplxSkeleton::Neutral(), zero
//     betas). betas are all zero so that an exact SMPL-X body model gives the same skeleton.
//   * Floor: kDemoFloorHeight = 0.0 m on the SMPL-X Y axis (= the robot frame's Z after
//     frame_conversion.h). On clean sequences, in every frame, the lowest of the four foot
//     joints (ankles 7/8, feet 10/11) is exactly at the floor (set with human FK), both feet
//     stay planted (no sliding: the legs are solved by IK around fixed ankle targets while the
//     pelvis sways), and trans.y ≈ 1.27 m (BEAT2's range is 1.1–1.35 m). Joint centres, not
//     the skin: the foot joints sit at the floor height, the ankles ≈ 5.8 cm above it.
//   * Arm-stroke energy follows the audio energy envelope with a lag of 0.10–0.20 s; the NCC
//     between wrist speed and E_a (metrics.md, zero lag) is recorded per sequence: typically
//     0.3–0.6 (mean ≈ 0.42, lowest ≈ 0.2 over 200 sequences of 20 s); with another
//     sequence's audio it is ≈ 0.1. Mean wrist speed ≈ 0.3 m/s (BEAT2: 0.25–0.27).
//
// Defect vocabulary (the exact strings in defects.json, key "defect"; assigned to the
// defective sequences in this order, cycling, so kinds spread evenly):
//   floating            the whole body raised by `magnitude` m (0.30–0.50) on the plateau
//                       frames (≥ 1.8 s), with 0.5 s cosine ramps before and after
//   ground_penetration  the whole body lowered by `magnitude` m (0.15–0.25), i.e. the feet
//                       that far below the floor, on the plateau frames (1.0–2.5 s), 0.4 s ramps
//   twisted_limb        one limb wrong on the plateau frames (1.0–2.5 s), 0.2 s ramps; "limb"
//                       says which, cycling in this order over a corpus: elbow_backwards /
//                       knee_backwards (the joint bent the wrong way by `magnitude` rad; a
//                       backwards knee also lifts/moves that foot) / arm_axial_twist (the
//                       upper arm rotated about its own bone axis by `magnitude` rad, > π)
//   nan_frames          poses and trans are NaN on the frames listed (5–20 frames)
//   root_teleport       trans jumps horizontally by `magnitude` m (1.2–2.0) on the frames
//                       listed (1–8 frames) and comes back
//   truncated_npz       the .npz file cut after `magnitude` (fraction 0.35–0.7) of its bytes:
//                       no end-of-central-directory record, numpy cannot open it
//   missing_audio       no wave16k/<id>.wav is written (magnitude 1: all of the motion)
//   length_mismatch     the audio is cut to `magnitude` (fraction 0.30–0.45) of the motion's
//                       duration; the span without audio is listed
//
// defects.json (nlohmann ordered JSON, 2-space indent):
//   { "generator": "ikeer make-demo-corpus", "seed": S, "fps": 30, "sample_rate": 16000,
//     "floor_height_m": 0.0, "floor_axis": "...", "defect_kinds": [...],
//     "counts": {"clean": n, "<kind>": n, ...},
//     "sequences": [ { "id", "split", "speaker", "frames", "motion_seconds", "audio_seconds",
//                      "ncc_wrist_speed_vs_audio_energy", "defect": "clean" | <kind>,
//                      for a defect: "frame_start", "frame_end" (end exclusive: the frames
//                      where the defect is fully in effect; ramps, if any, lie outside;
//                      the whole sequence for truncated_npz / missing_audio, the frames past
//                      the end of the audio for length_mismatch), "time_start_s",
//                      "time_end_s" (= frame / 30), "ramp_s", "magnitude", "magnitude_unit",
//                      "detail" (one sentence), and "limb" for twisted_limb }, ... ] }
//   Sequences are listed in id order. ncc_wrist_speed_vs_audio_energy is measured on the
//   clean motion and the full audio, before any defect is applied.
//   audio_seconds is 0 for missing_audio and the cut length for length_mismatch.
//
// Determinism: everything derives from `seed` through DemoRandom (std::mt19937_64, own
// uniform transforms, so libstdc++'s distributions never matter); the files are byte-
// identical for the same seed and options (same build). Single-threaded on purpose.
#pragma once

#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

namespace ikeer::demo {

inline constexpr double kDemoFps = 30.0;
inline constexpr int kDemoSampleRate = 16000;
// Height (SMPL-X Y = robot Z, metres) of the lowest foot joint on clean frames.
inline constexpr double kDemoFloorHeight = 0.0;

// The seeded random source of the generators. Uniform draws are computed here from the raw
// 64-bit engine output, so the stream is the same with every standard library.
class DemoRandom {
 public:
  explicit DemoRandom(uint64_t seed) : engine_(seed) {}

  // A seed for an independent child stream (SplitMix64 of the next engine output), so adding a
  // draw in one generator does not shift the numbers of another.
  uint64_t ChildSeed();
  double Uniform();                      // [0, 1)
  double Uniform(double lo, double hi);  // [lo, hi)
  int UniformInt(int lo, int hi);        // [lo, hi], inclusive
  bool Bernoulli(double p) { return Uniform() < p; }

 private:
  std::mt19937_64 engine_;
};

struct DemoCorpusOptions {
  std::string out_dir;    // required
  int sequences = 12;     // 1 … kMaxDemoSequences
  double seconds = 20.0;  // motion length per sequence, 6 … 600
  uint64_t seed = 1;
  // round(fraction · sequences) sequences get one defect. The defaults give 5 defective
  // sequences (the first five kinds); 12 sequences at 0.67 show all eight kinds once.
  double defect_fraction = 0.4;
  bool force = false;  // replace an earlier demo corpus in out_dir
};

// Ids are unique (speaker, index) pairs: 8 speakers × 118 speech indices.
inline constexpr int kMaxDemoSequences = 8 * 118;

struct DemoCorpusSummary {
  std::string out_dir;  // absolute
  int sequences = 0;
  int clean = 0;
  int defective = 0;
  std::map<std::string, int> defects_by_kind;
  std::map<std::string, int> sequences_by_split;
  int npz_files = 0;
  int wav_files = 0;
  double motion_seconds = 0.0;  // total
  double mean_clean_ncc = 0.0;  // mean NCC(wrist speed, E_a) over clean sequences
  double min_clean_ncc = 0.0;
};

// Throws ikeer::Error naming the option when `options` is out of range.
void ValidateDemoCorpusOptions(const DemoCorpusOptions& options);

// Writes the corpus. out_dir is created if needed; if it already holds files, Error unless
// `force` (then only the generator's own outputs — smplxflame_30/, wave16k/,
// train_test_split.csv, defects.json — are removed first). Errors name the path.
DemoCorpusSummary MakeDemoCorpus(const DemoCorpusOptions& options);

// A human-readable multi-line summary (what was written, where, clean/defective counts).
std::string FormatDemoCorpusSummary(const DemoCorpusSummary& summary);

}  // namespace ikeer::demo
