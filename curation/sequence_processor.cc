#include "curation/sequence_processor.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <string>
#include <utility>

#include "curation/core/frame_ranges.h"
#include "io/error.h"

namespace ikeer::curation {
namespace {

using nlohmann::json;

// One stage run in the ledger's trace (what stats.json counts): `decision` is keep/drop/fail,
// or "trim" for a drop the trim policy turned into a cut.
json TraceEntry(const StageOutcome& o, const char* decision) {
  json t = {{"stage", o.stage}, {"decision", decision}, {"seconds", o.seconds}};
  if (!o.reason.empty()) t["reason"] = o.reason;
  return t;
}

}  // namespace

ProcessedSequence SequenceProcessor::Run(Sequence seq, json* trace) {
  ProcessedSequence out;
  *trace = json::array();
  RunFrom(std::move(seq), 0, 0, &out, trace);
  return out;
}

StageOutcome SequenceProcessor::RunStage(size_t k, Sequence& seq, std::vector<FrameRange>* bad) {
  StageOutcome o;
  o.stage = job_.stages[k].id;
  const auto t0 = std::chrono::steady_clock::now();
  StageResult r;
  try {
    r = stages_[k]->Process(seq);
  } catch (const Error& e) {
    r = StageResult::Fail("error", e.what());
  } catch (const std::exception& e) {
    r = StageResult::Fail("internal_error", std::string("unexpected: ") + e.what());
  }
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  o.decision = r.decision;
  o.reason = std::move(r.reason);
  o.details = std::move(r.details);
  o.metrics = std::move(r.metrics);
  *bad = std::move(r.bad_frames);
  return o;
}

// Stages k... on `seq`; its final record (or, when cut, its pieces') goes to out->pieces.
void SequenceProcessor::RunFrom(Sequence seq, size_t k, int depth, ProcessedSequence* out,
                                json* trace) {
  for (; k < stages_.size(); ++k) {
    std::vector<FrameRange> bad;
    StageOutcome o = RunStage(k, seq, &bad);
    if (o.decision == Decision::kDrop && job_.trim.enabled() && !bad.empty() &&
        Cut(seq, k, depth, &o, bad, out, trace)) {
      return;
    }
    trace->push_back(TraceEntry(o, DecisionName(o.decision)));
    const bool stop = o.decision != Decision::kKeep;
    seq.outcomes.push_back(std::move(o));
    if (stop) break;
  }
  if (depth == 0) out->source_frames = seq.frames();
  out->pieces.push_back(std::move(seq));
}

// Cuts `seq` at the frames stage k blamed and runs the clean pieces on from stage k. Returns
// false when nothing is kept (the drop stands; the attempt is recorded) or, turning *o into a
// failure, when the record cannot be sliced.
bool SequenceProcessor::Cut(Sequence& seq, size_t k, int depth, StageOutcome* o,
                            std::vector<FrameRange> bad, ProcessedSequence* out, json* trace) {
  const int T = seq.frames();
  std::sort(bad.begin(), bad.end(),
            [](const FrameRange& a, const FrameRange& b) { return a.begin < b.begin; });
  std::vector<FrameRange> blamed;  // clipped to the record, merged
  for (const FrameRange& r : bad) {
    const FrameRange c{std::max(0, r.begin), std::min(T, r.end)};
    if (c.end <= c.begin) continue;
    if (!blamed.empty() && c.begin <= blamed.back().end) {
      blamed.back().end = std::max(blamed.back().end, c.end);
    } else {
      blamed.push_back(c);
    }
  }
  if (blamed.empty()) return false;  // no frame of this record: a plain drop

  const int offset = seq.frame_offset;
  auto source = [offset](std::vector<FrameRange> ranges) {
    for (FrameRange& r : ranges) r = {r.begin + offset, r.end + offset};
    return ranges;
  };
  TrimCut cut;
  cut.stage = o->stage;
  cut.reason = o->reason;
  cut.details = o->details;
  cut.metrics = o->metrics;
  cut.seconds = o->seconds;
  cut.depth = depth;
  cut.span = {offset, offset + T};
  cut.bad = source(blamed);
  if (depth >= job_.trim.max_depth) {
    cut.note =
        "trim.max_depth " + std::to_string(job_.trim.max_depth) + " reached: the piece is dropped";
    out->cuts.push_back(std::move(cut));
    return false;
  }
  const double fps = seq.fps();
  const int min_frames = job_.trim.MinPieceFrames(fps);
  const std::vector<FrameRange> pieces =
      CleanPieces(Dilate(blamed, job_.trim.MarginFrames(fps), T), T, min_frames);
  if (pieces.empty()) {
    cut.note = "no clean piece of at least " + std::to_string(min_frames) +
               " frames (trim.min_piece_s) is left: dropped";
    out->cuts.push_back(std::move(cut));
    return false;
  }
  std::vector<Sequence> children;
  try {
    for (const FrameRange& p : pieces) children.push_back(SliceSequence(seq, p));
  } catch (const Error& e) {
    *o = {o->stage, Decision::kFail, "trim_error", e.what(), o->metrics, o->seconds};
    return false;
  }
  cut.pieces = source(pieces);
  out->cuts.push_back(std::move(cut));
  if (depth == 0) {
    out->source_frames = T;
    out->shared_outcomes = seq.outcomes.size();
  }
  trace->push_back(TraceEntry(*o, "trim"));
  seq = Sequence();  // the pieces hold what is still needed
  for (Sequence& child : children) RunFrom(std::move(child), k, depth + 1, out, trace);
  return true;
}

}  // namespace ikeer::curation
