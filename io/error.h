// The one exception type ikeer throws for bad input and bad configuration.
//
// Every message names *what* is wrong and *where* (a file path, a config key, a member of
// an archive), because the person reading it is usually looking at a batch log of thousands
// of sequences. The engine catches `Error` per sequence, records it in that sequence's report
// and goes on; anything else escaping a stage is a bug.
#pragma once

#include <stdexcept>
#include <string>

namespace ikeer {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Throws Error(message) unless `condition` holds. Cheap enough for argument checks on hot
// paths (the message is only built when it fails when passed as a literal).
inline void Check(bool condition, const std::string& message) {
  if (!condition) throw Error(message);
}

}  // namespace ikeer
