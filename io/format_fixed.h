// A number with a fixed count of decimals ("%.*f"), for the figures quoted in reports' details
// and logs: one formatter, so every message prints a value the same way.
#pragma once

#include <cstdio>
#include <string>

namespace ikeer::io {

inline std::string FormatFixed(double v, int digits = 3) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

}  // namespace ikeer::io
