#pragma once
// Reads a PNG back far enough to tell a picture from a blank page (zlib only).
#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "cli_fixtures.hpp"

namespace steadyfeed::test {

// Number of distinct scanlines (filter byte included) of a non-interlaced PNG: a blank picture
// has one or two, a plot hundreds.
inline std::size_t distinct_png_rows(const std::filesystem::path& png) {
  const std::string data = read_file(png);
  auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = v << 8 | static_cast<unsigned char>(data[at + i]);
    return v;
  };
  const std::uint32_t w = be32(16), h = be32(20);
  const int channels = data[25] == 6 ? 4 : data[25] == 2 ? 3 : 1;
  std::string idat;
  for (std::size_t at = 8; at + 8 <= data.size();) {
    const std::uint32_t len = be32(at);
    if (data.compare(at + 4, 4, "IDAT") == 0) idat += data.substr(at + 8, len);
    at += 12 + len;
  }
  const std::size_t stride = 1 + static_cast<std::size_t>(w) * channels * (data[24] / 8);
  std::string raw(stride * h, '\0');
  uLongf size = raw.size();
  EXPECT_EQ(uncompress(reinterpret_cast<Bytef*>(raw.data()), &size,
                       reinterpret_cast<const Bytef*>(idat.data()), idat.size()),
            Z_OK);
  std::set<std::string> rows;
  for (std::size_t y = 0; y < h; ++y) rows.insert(raw.substr(y * stride, stride));
  return rows.size();
}

}  // namespace steadyfeed::test
