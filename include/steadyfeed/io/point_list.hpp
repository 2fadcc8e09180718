#pragma once
// Reading a polyline from a plain text point list (planning time; may throw steadyfeed::Error).

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <istream>
#include <string>
#include <vector>

namespace steadyfeed {

// One polyline vertex with the input line it came from.
struct ListedPoint {
  Eigen::Vector3d position;  // [mm]
  std::size_t line = 0;      // 1-based line in the point list
};

// Reads one `x,y,z` or `x y z` triple per line [mm]; `#` starts a comment, blank lines are
// skipped. Throws Error(ErrorKind::input) naming `file_name`, the line and the column of the first
// malformed or non-finite number, or of a line with other than three numbers.
//
//   std::ifstream in("path.csv");
//   std::vector<ListedPoint> points = read_point_list(in, "path.csv");
std::vector<ListedPoint> read_point_list(std::istream& in, const std::string& file_name);

// The same list a piece at a time, so that a list of any length is held a piece at a time:
// calls `on_piece(points, more)` with consecutive pieces of at most `piece_size` points (at
// least 1), `more` false on the last call, which may hold no points. Throws as above, after
// handing over the pieces before the bad line.
void read_point_list(
    std::istream& in, const std::string& file_name, std::size_t piece_size,
    const std::function<void(std::vector<ListedPoint>& points, bool more)>& on_piece);

}  // namespace steadyfeed
