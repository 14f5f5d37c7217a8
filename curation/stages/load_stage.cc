#include "curation/stages/load_stage.h"

#include <cmath>
#include <filesystem>

#include "curation/core/products.h"
#include "io/audio_features.h"
#include "io/beat2_corpus.h"
#include "io/hash.h"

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
      : corpus_(CorpusOf(r)), drop_missing_audio_(p.GetString("missing_audio") == "drop") {
    mel_.n_fft = static_cast<int>(p.GetInt("n_fft"));
    mel_.win_length = mel_.n_fft;
    mel_.n_mels = 80;
    mel_.fmin = p.GetDouble("fmin");
    mel_.fmax = p.GetDouble("fmax");
  }

  StageResult Process(Sequence& seq) override {
    Metrics m;
    try {
      seq.motion = corpus_.LoadMotionAndHash(seq.ref, &seq.source_hash);
    } catch (const io::MotionShapeError& e) {
      return StageResult::Drop("shape_mismatch", e.what());
    } catch (const Error& e) {
      return StageResult::Fail("unreadable_motion", e.what());
    }
    const int T = seq.motion->frames();
    const double fps = seq.motion->fps;
    m["frames"] = T;
    m["fps"] = fps;
    m["duration_s"] = T / fps;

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
    if (!audio_problem.empty()) r.details = audio_problem;
    return r;
  }

 private:
  const io::Corpus& corpus_;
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
      "load", "decode motion (.npz) and audio (.wav), align them by time, compute log-mel and E_a",
      std::move(d),
      [](const Params& p, const JobResources& r) { return std::make_unique<LoadStage>(p, r); }};
  info.makes_products = {kProductMotion, kProductAudio};
  return info;
}

}  // namespace ikeer::curation
