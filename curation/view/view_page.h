// `ikeer view`'s page: one self-contained HTML file that plays curated samples in a browser,
// offline and from disk (no server, no network): three.js (from the Debian package libjs-three,
// inlined when the page is written), the viewer's own script and style (curation/view/viewer.js
// and viewer.css, compiled into the program), and the data of view_data.h as JSON with the
// numeric arrays as base64 little-endian float32 — one <script type="application/json"> per
// sample, decoded only when the sample is shown, so a page of a whole run opens fast.
//
//   ViewRun run{"demo", robot, samples, 0};
//   io::WriteFileAtomically("view.html", RenderViewPage(run, FindThreeJs()));
//
// The page exposes `window.ikeerView` for scripted use (tests, `ikeer render`): `ready`,
// `setFrame(i)`, `selectSample(key)`, `setMarkers(on)`, `setHuman("off"|"beside"|"over")`,
// `camera()` → {view, projection (column-major 4x4), canvas {x, y, width, height}}, and
// `errors` (script errors caught on the page). The URL hash `#sample=KEY&frame=N&markers=1&
// human=MODE&layout=render` sets the same at load.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "curation/view/view_data.h"

namespace ikeer::curation::view {

struct ViewRun {
  std::string title;  // job name
  ViewRobot robot;
  std::vector<ViewSample> samples;  // picker order; has_data ones are playable
  int initial = 0;                  // sample shown first
  std::string note;                 // shown under the title (e.g. why the human is missing)
};

// The JavaScript the page inlines: three.js and its OrbitControls.
struct ThreeJs {
  std::filesystem::path dir;
  std::string three;           // three.min.js
  std::string orbit_controls;  // examples/js/controls/OrbitControls.js
};

// Finds three.js: $IKEER_THREE_DIR, then /usr/share/javascript/three (libjs-three). Throws
// Error listing where it looked (install it with tools/install-deps).
ThreeJs FindThreeJs();

std::string RenderViewPage(const ViewRun& run, const ThreeJs& three);

// Standard base64 of raw bytes (the page decodes with atob).
std::string Base64(const void* data, size_t bytes);

}  // namespace ikeer::curation::view
