#include "curation/exports/retargeted_csv.h"

#include <Eigen/Geometry>
#include <charconv>

#include "io/error.h"
#include "retarget/robot_trajectory.h"

namespace ikeer::curation {
namespace {

void Append(double v, std::string* out) {
  Check(std::isfinite(v), "retargeted CSV: a non-finite value");
  if (v == 0.0) v = 0.0;  // no "-0"
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, r.ptr);
}

}  // namespace

std::string EncodeRetargetedCsv(const retarget::RobotTrajectory& r, int begin, int end) {
  std::string out;
  const int n = static_cast<int>(r.q.cols());
  out.reserve(static_cast<size_t>(end - begin) * (7 + n) * 12);
  for (int s = begin; s < end; ++s) {
    Eigen::Quaterniond q = r.R_WR[s].normalized();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    const double row_head[7] = {r.p_WR(s, 0), r.p_WR(s, 1), r.p_WR(s, 2), q.x(),
                                q.y(),        q.z(),        q.w()};
    for (int c = 0; c < 7; ++c) {
      if (c > 0) out += ',';
      Append(row_head[c], &out);
    }
    for (int j = 0; j < n; ++j) {
      out += ',';
      Append(r.q(s, j), &out);
    }
    out += '\n';
  }
  return out;
}

}  // namespace ikeer::curation
