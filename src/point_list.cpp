#include "steadyfeed/io/point_list.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "steadyfeed/plan/error.hpp"

namespace steadyfeed {

std::vector<ListedPoint> read_point_list(std::istream& in, const std::string& file_name) {
  std::vector<ListedPoint> all;
  read_point_list(in, file_name, std::numeric_limits<std::size_t>::max(),
                  [&](std::vector<ListedPoint>& points, bool) {
                    if (all.empty())
                      all.swap(points);
                    else
                      all.insert(all.end(), points.begin(), points.end());
                  });
  return all;
}

void read_point_list(std::istream& in, const std::string& file_name, std::size_t piece_size,
                     const std::function<void(std::vector<ListedPoint>&, bool)>& on_piece) {
  piece_size = std::max<std::size_t>(piece_size, 1);
  std::vector<ListedPoint> points;
  std::string text;
  std::size_t line_no = 0;
  while (std::getline(in, text)) {
    ++line_no;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    const std::size_t hash = text.find('#');
    if (hash != std::string::npos) text.resize(hash);
    double values[3];
    int count = 0;
    std::size_t i = 0;
    auto is_separator = [](char c) { return c == ' ' || c == '\t' || c == ','; };
    while (i < text.size()) {
      while (i < text.size() && is_separator(text[i])) ++i;
      if (i >= text.size()) break;
      std::size_t end = i;
      while (end < text.size() && !is_separator(text[end])) ++end;
      const std::string word = text.substr(i, end - i);
      SourceLocation where{file_name, line_no, i + 1, word};
      if (count == 3)
        throw Error(ErrorKind::input, "more than three numbers on a point line", where);
      // from_chars rejects a leading '+', which hand-written lists use; skip it.
      const char* first = word.data() + (word.size() > 1 && word[0] == '+' ? 1 : 0);
      const char* last = word.data() + word.size();
      const auto result = std::from_chars(first, last, values[count]);
      if (result.ec != std::errc() || result.ptr != last)
        throw Error(ErrorKind::input, "not a number", where);
      if (!std::isfinite(values[count]))
        throw Error(ErrorKind::input, "coordinate is not finite", where);
      ++count;
      i = end;
    }
    if (count == 0) continue;
    if (count != 3)
      throw Error(ErrorKind::input,
                  "expected three coordinates x y z, found " + std::to_string(count),
                  SourceLocation{file_name, line_no, 1, text});
    if (points.size() == piece_size) {
      on_piece(points, true);
      points.clear();
    }
    points.push_back({Eigen::Vector3d(values[0], values[1], values[2]), line_no});
  }
  if (in.bad()) throw Error(ErrorKind::input, "read error", SourceLocation{file_name, 0, 0, ""});
  on_piece(points, false);
}

}  // namespace steadyfeed
