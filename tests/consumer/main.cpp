// A program outside the source tree that finds the installed package and uses it.
#include <steadyfeed/core/arc_length.hpp>
#include <steadyfeed/core/bezier.hpp>

#include <cmath>
#include <cstdio>

int main() {
  const steadyfeed::Line<3> line(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3, 4, 0));
  const double length = steadyfeed::total_length(line);
  std::printf("length %.17g\n", length);
  return std::fabs(length - 5.0) < 1e-15 ? 0 : 1;
}
