#include "curation/stages/load_stage.h"

#include <cmath>
#include <filesystem>

#include "curation/core/products.h"
#include "io/audio_features.h"
#include "io/beat2_corpus.h"
#include "io/hash.h"
#include "io/motion_resampling.h"
#include "retarget/skeleton_map.h"

namespace ikeer::curation {
namespace {

// The corpus records are decoded through: the job's, or (stages built without a job, in unit
// tests) a BEAT2 reader of the paths in the refs.
const io::Corpus& CorpusOf(const JobResources& r) {
  static const io::Beat2Corpus fallback;
  return r.corpus ? *r.corpus : fallback;
}

class LoadStage : public Stage {
 public:
  LoadStage(const Params& p, const JobResources& r)
      : corpus_(CorpusOf(r)),
        resources_(r),
        drop_missing_audio_(p.GetString("missing_audio") == "drop") {
    mel_.n_fft = static_cast<int>(p.GetInt("n_fft"));
    mel_.win_length = mel_.n_fft;
    mel_.n_mels = 80;
    mel_.fmin = p.GetDouble("fmin");
    mel_.fmax = p.GetDouble("fmax");
  }

  StageResult Process(Sequence& seq) override {
    Metrics m;
    io::SourceMotion source;
    try {
      source = corpus_.LoadSource(seq.ref, &seq.source_hash);
      seq.source_fps = source.fps();
      // One rate for the whole job: the audio alignment and every metric use the output rate.
      const double target = resources_.target_fps;
      if (target > 0 && source.smplx) source.smplx = io::ResampleMotion(*source.smplx, target);
      if (target > 0 && source.joints) source.joints = io::ResampleMotion(*source.joints, target);
    } catch (const io::MotionShapeError& e) {
      return StageResult::Drop("shape_mismatch", e.what());
    } catch (const Error& e) {
      return StageResult::Fail("unreadable_motion", e.what());
    }
    seq.source_format = corpus_.format();
    seq.source_skeleton = source.joints && resources_.skeleton_map != nullptr
                              ? resources_.skeleton_map->skeleton()
                              : source.skeleton;
    seq.motion = std::move(source.smplx);
    seq.joints = std::move(source.joints);
    const int T = seq.frames();
    const double fps = seq.fps();
    m["frames"] = T;
    m["fps"] = fps;
    m["duration_s"] = T / fps;
    if (seq.source_fps != fps) m["source_fps"] = seq.source_fps;

    io::Audio audio;
    std::string audio_problem;
    if (seq.ref.audio_path.empty()) {
      audio_problem = seq.ref.id + ": the sequence has no audio file";
    } else if (!std::filesystem::exists(seq.ref.audio_path)) {
      audio_problem = seq.ref.audio_path + ": audio file not found";
    } else {
      try {
        audio = corpus_.LoadAudio(seq.ref);
      } catch (const Error& e) {
        audio_problem = e.what();
      }
    }
    seq.has_audio = audio_problem.empty();
    m["has_audio"] = seq.has_audio ? 1 : 0;
    if (!seq.has_audio && drop_missing_audio_) {
      return StageResult::Drop("audio_missing", audio_problem, m);
    }
    seq.audio_source_s = audio.duration_s();
    m["audio_s"] = seq.audio_source_s;
    io::AudioSpan span = io::AudioForMotion(audio, T, fps);
    seq.audio = std::move(span.audio);
    seq.audio_overlap_s = seq.has_audio ? span.overlap_s : 0.0;
    m["audio_overlap_s"] = seq.audio_overlap_s;
    const io::FeatureMatrix power = io::MelPowerAtFrames(seq.audio, T, fps, mel_);
    seq.log_mel = io::LogMel(power);
    seq.audio_energy = io::EnergyEnvelope(power);
    StageResult r = StageResult::Keep(std::move(m));
    std::string details = audio_problem;
    for (const std::string& w : source.warnings) details += (details.empty() ? "" : "; ") + w;
    r.details = details;
    return r;
  }

 private:
  const io::Corpus& corpus_;
  const JobResources& resources_;
  const bool drop_missing_audio_;
  io::MelParams mel_;
};

}  // namespace

StageInfo LoadStageInfo() {
  ParamDecls d;
  d.String("missing_audio", "mark",
           "missing/unreadable audio: 'mark' it for the plausibility filter, or 'drop' here",
           {"mark", "drop"})
      .Int("n_fft", 1024, 64, 16384, "STFT size of the log-mel features (samples at 16 kHz)")
      .Double("fmin", 0.0, 0.0, 8000.0, "lowest mel band edge (Hz)")
      .Double("fmax", 8000.0, 100.0, 8000.0, "highest mel band edge (Hz)");
  StageInfo info{
      "load",
      "decode motion (BEAT2/AMASS .npz, BVH) and audio (.wav), resample to corpus.fps, align "
      "them by time, compute log-mel and E_a",
      std::move(d),
      [](const Params& p, const JobResources& r) { return std::make_unique<LoadStage>(p, r); }};
  info.makes_products = {kProductMotion, kProductAudio};
  return info;
}

}  // namespace ikeer::curation
