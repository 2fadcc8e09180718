// HugePageAllocator: large arrays on aligned, advised 2 MiB pages, small ones as before, and a
// long path's segments on huge pages as Linux reports them in /proc/self/smaps.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "steadyfeed/huge_pages.hpp"
#include "steadyfeed/path_builder.hpp"

namespace {

using steadyfeed::PathArray;
using steadyfeed::detail::huge_page_size;
using steadyfeed::detail::huge_page_threshold;

std::uintptr_t address(const void* p) {
  return reinterpret_cast<std::uintptr_t>(p);
}

// Whether transparent huge pages can back an madvised mapping here.
bool huge_pages_available() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
  std::getline(in, mode);
  return mode.find("[always]") != std::string::npos || mode.find("[madvise]") != std::string::npos;
}

// Huge-page kilobytes Linux reports for the mapping that holds `p` [KiB].
long huge_kilobytes_at(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    unsigned long long lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = lo <= address(p) && address(p) < hi;
      continue;
    }
    if (inside && line.rfind("AnonHugePages:", 0) == 0)
      return std::stol(line.substr(std::string("AnonHugePages:").size()));
  }
  return -1;
}

TEST(HugePageAllocator, LargeArraysStartOnAHugePageAndSmallOnesAsBefore) {
  PathArray<double> large;
  large.reserve(huge_page_threshold / sizeof(double));
  EXPECT_EQ(address(large.data()) % huge_page_size, 0u);
  large.assign(large.capacity(), 1.5);
  PathArray<double> small(100, 2.5);
  EXPECT_EQ(small[99], 2.5);
  EXPECT_EQ(address(small.data()) % alignof(double), 0u);
  // Growing past the threshold moves the elements into the huge-page array intact.
  for (int i = 0; i < 1 << 20; ++i) small.push_back(i);
  EXPECT_EQ(small[100 + 123456], 123456.0);
  EXPECT_EQ(address(small.data()) % huge_page_size, 0u);
}

TEST(HugePageAllocator, ALongPathIsOnHugePages) {
  if (!huge_pages_available()) GTEST_SKIP() << "transparent huge pages are disabled";
  std::vector<Eigen::Vector3d> zigzag;
  for (int k = 0; k < 60000; ++k) zigzag.emplace_back(1.0 * k, (k % 2) * 0.7, 0.0);
  steadyfeed::PathSettings settings;
  settings.blend = {steadyfeed::BlendShape::parabola, steadyfeed::BlendSizing::delta, 0.2, 1.0};
  const steadyfeed::PathSet set = steadyfeed::build_paths(zigzag, settings);
  const auto& segments = set.runs.at(0).segments();
  ASSERT_GE(segments.size() * sizeof(segments[0]), 4 * huge_page_size);
  // All but possibly the last, partly written page: 2 MiB each.
  EXPECT_GE(huge_kilobytes_at(segments.data()), 2 * 2048);
}

}  // namespace
