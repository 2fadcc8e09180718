// HugePageAllocator: large arrays on aligned, advised 2 MiB pages, small ones as before, and a
// long path's segments advised as Linux reports it in /proc/self/smaps.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "steadyfeed/core/huge_pages.hpp"
#include "steadyfeed/plan/path_builder.hpp"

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

// The smaps lines Linux reports for the mapping that holds `p`, empty if none does.
std::vector<std::string> mapping_at(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  std::vector<std::string> lines;
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    unsigned long long lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      if (inside) break;
      inside = lo <= address(p) && address(p) < hi;
      continue;
    }
    if (inside) lines.push_back(line);
  }
  return lines;
}

// Whether the mapping's VmFlags carry "hg", the mark madvise(MADV_HUGEPAGE) leaves.
bool advised_huge(const std::vector<std::string>& mapping) {
  for (const std::string& line : mapping)
    if (line.rfind("VmFlags:", 0) == 0) return (line + " ").find(" hg ") != std::string::npos;
  return false;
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

// The advice itself is checked, in VmFlags: whether the kernel then finds free 2 MiB pages
// depends on the machine's memory, so AnonHugePages is only reported.
TEST(HugePageAllocator, ALongPathIsAdvisedHugePages) {
  if (!huge_pages_available()) GTEST_SKIP() << "transparent huge pages are disabled";
  std::vector<Eigen::Vector3d> zigzag;
  for (int k = 0; k < 60000; ++k) zigzag.emplace_back(1.0 * k, (k % 2) * 0.7, 0.0);
  steadyfeed::PathSettings settings;
  settings.blend = {steadyfeed::BlendShape::parabola, steadyfeed::BlendSizing::delta, 0.2, 1.0};
  const steadyfeed::PathSet set = steadyfeed::build_paths(zigzag, settings);
  const auto& segments = set.runs.at(0).segments();
  ASSERT_GE(segments.size() * sizeof(segments[0]), 4 * huge_page_size);
  const std::vector<std::string> mapping = mapping_at(segments.data());
  ASSERT_FALSE(mapping.empty());
  EXPECT_TRUE(advised_huge(mapping));
  for (const std::string& line : mapping)
    if (line.rfind("AnonHugePages:", 0) == 0) std::printf("segments' mapping: %s\n", line.c_str());
  // A small array is left alone.
  const PathArray<double> small(1000, 1.0);
  EXPECT_FALSE(advised_huge(mapping_at(small.data())));
}

}  // namespace
