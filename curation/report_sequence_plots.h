// Per-sequence time plots for the run report (html_report.h), shown instead of histograms when
// a run has few samples (a histogram of one value is one bar): for one sample, from the shard
// by the viewer's loader (view/view_data.h),
//   - E_m (the upper-body links' motion energy) and E_a (the speech's log-mel energy), both
//     z-normalised on one axis, so their co-movement (the method's NCC) is visible;
//   - the sole heights of both feet, with the frames in contact shaded;
//   - the source sequence as a strip: the kept pieces, this sample, and each cut-away range
//     labelled with its stage/reason (reports/<id>.json).
// Pure SVG text (no script), deterministic for the same sample.
#pragma once

#include <string>

#include "curation/view/view_data.h"

namespace ikeer::curation {

// `view_href`: link of the title to the sample in the viewer page ("" = no link).
std::string SequenceTimePlotSvg(const view::ViewSample& sample, const std::string& view_href);

}  // namespace ikeer::curation
