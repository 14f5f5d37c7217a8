// A number with a fixed count of decimals (printf's "%.*f"), for the figures quoted in reports'
// details and logs: one formatter, so every message prints a value the same way. (The report's
// charts use curation/svg_chart.h's FormatFixed, which also drops the sign of "-0.00" and spells
// non-finite values; messages keep printf's spelling, which the shipped reports have always had.)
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
