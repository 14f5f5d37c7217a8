// The browser viewer's own markup, style and script (viewer.html, viewer.css, viewer.js beside
// this file), compiled into the program by CMake (viewer_assets.cc.in) so `ikeer view` writes
// a page without looking for files at run time.
#pragma once

namespace ikeer::curation::view {

extern const char* const kViewerHtml;  // the <body> markup before the scripts
extern const char* const kViewerCss;
extern const char* const kViewerJs;

}  // namespace ikeer::curation::view
