// Writing a whole file so that readers (and a crash) see either the old file or the complete
// new one, never a torn one: the bytes go to a unique temporary file beside it, which is
// fsync'ed and renamed into place. The one atomic writer of the project: run files, reports,
// the manifest's companions, npy/npz outputs, reachability maps and viewer pages all use it.
#pragma once

#include <string>
#include <string_view>

namespace ikeer::io {

// Creates the parent folder if needed, writes `bytes` to a temporary file in it (unique per
// process and call, so threads may write different files at once), fsyncs it and renames it onto
// `path`. On any failure the temporary is removed and Error names `path` and the cause (e.g.
// "write failed: No space left on device"); `path` itself is then untouched.
void WriteFileAtomically(const std::string& path, std::string_view bytes);

}  // namespace ikeer::io
