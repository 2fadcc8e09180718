// Compiled with -fno-exceptions -fno-rtti: proves firmware can include the real-time headers.
// It also runs them, so the code paths are instantiated, not just parsed.
#include <cmath>
#include <cstdio>

#include "steadyfeed/arc_length.hpp"
#include "steadyfeed/bezier.hpp"
#include "steadyfeed/rational_bezier.hpp"

int main() {
  const steadyfeed::QuadraticBezier<3> b(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0),
                                         Eigen::Vector3d(1, 1, 0));
  const steadyfeed::RationalQuadratic<3> r(b.control_points(), Eigen::Vector3d(1, 0.5, 1));
  const double s = steadyfeed::total_length(b) + steadyfeed::total_length(r) +
                   b.jet(0.3).second.norm() + r.jet(0.3).second.norm();
  std::printf("%.6f\n", s);
  return std::isfinite(s) ? 0 : 1;
}
