// write_shortest() against std::to_chars (the reference it must equal byte for byte) and against
// strtod (it must read back to the same bits), on random bit patterns, on the values planner_cli
// prints and on the boundaries where fixed and scientific notation trade places.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "steadyfeed/io/shortest_double.hpp"

namespace {

using steadyfeed::shortest_double_max;
using steadyfeed::shortest_double_room;
using steadyfeed::write_shortest;

std::string ours(double x) {
  char buf[shortest_double_room + 8];
  std::memset(buf, '#', sizeof buf);
  const char* end = write_shortest(buf, x);
  EXPECT_LE(static_cast<std::size_t>(end - buf), shortest_double_max);
  EXPECT_EQ(buf[shortest_double_room], '#') << "wrote past its room";
  return std::string(static_cast<const char*>(buf), end);
}

std::string reference(double x) {
  char buf[64];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
}

std::uint64_t bits_of(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

// Counts mismatches so that one failure does not print a million lines.
struct Compare {
  int mismatches = 0;
  void operator()(double x) {
    const std::string got = ours(x), want = reference(x);
    if (got != want && ++mismatches <= 5)
      ADD_FAILURE() << "bits 0x" << std::hex << bits_of(x) << ": got " << got << ", want " << want;
    if (std::isfinite(x) && bits_of(std::strtod(got.c_str(), nullptr)) != bits_of(x) &&
        ++mismatches <= 5)
      ADD_FAILURE() << got << " does not read back to bits 0x" << std::hex << bits_of(x);
  }
};

TEST(ShortestDouble, EqualsToCharsOnRandomBitPatterns) {
  std::mt19937_64 rng(20261216);
  Compare compare;
  for (int i = 0; i < 400000; ++i) {
    double x;
    const std::uint64_t b = rng();
    std::memcpy(&x, &b, sizeof x);
    if (std::isnan(x)) continue;
    compare(x);
  }
  EXPECT_EQ(compare.mismatches, 0);
}

TEST(ShortestDouble, EqualsToCharsOnSetpointLikeValues) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> position(-500, 500), small(-1e-3, 1e-3);
  Compare compare;
  for (int k = 0; k < 200000; ++k) {
    compare(k * 1e-3);                                // times on a 1 ms grid
    compare(static_cast<double>(k) / 3);              // repeating decimals
    compare(position(rng));                           // positions [mm]
    compare(small(rng));                              // tiny velocities and near-zero coordinates
    compare(std::ldexp(position(rng), -(k % 1100)));  // down into the subnormals
  }
  EXPECT_EQ(compare.mismatches, 0);
}

// Decimals of at most three places take a shortcut past Dragonbox (1e-3 <= x < 1e7): every one
// of them up to 200, a sweep on to 1e7 and past it, the doubles either side of each (which
// must not take it), products k * 1e-3 (which often are not such decimals), and the range ends.
TEST(ShortestDouble, EqualsToCharsOnShortDecimals) {
  Compare compare;
  const auto around = [&](double x) {
    compare(x);
    compare(std::nextafter(x, 0.0));
    compare(std::nextafter(x, 1e300));
    compare(-x);
  };
  for (std::int64_t k = 1; k <= 200000; ++k) around(static_cast<double>(k) / 1000);
  for (std::int64_t k = 200000; k <= 10001000000; k += 99991) {
    around(static_cast<double>(k) / 1000);
    compare(static_cast<double>(k) * 1e-3);
  }
  for (const double x : {1e-3, 1e7, 9999999.999, 0.0015, 123.4565, 0.1 + 0.2, 1e-3 * 7}) around(x);
  EXPECT_EQ(compare.mismatches, 0);
}

// The digits are written in two blocks of eight below the leading one. An integer x 10^8 + y
// below 2^53 whose last digit is not zero prints all of its digits where they stand (no trailing
// zero is stripped): x fills the first block and y the second. Every value of the first block's
// low half and of its high half up to 9007 (beyond that x 10^8 passes 2^53), every value of the
// second block's halves, every digit in every position, and a million random pairs.
TEST(ShortestDouble, EqualsToCharsOnEveryDigitInEveryBlockPosition) {
  Compare compare;
  // y | 1 keeps the last digit odd, so nonzero.
  const auto both = [&](std::uint64_t x, std::uint64_t y) {
    compare(static_cast<double>(x * 100000000 + (y | 1)));
  };
  for (std::uint64_t half = 0; half < 10000; ++half) {
    both(half, half * 10000 + 1);                    // first block's low half, second's high half
    both(1, 10000 * (9999 - half) + half);           // second block's low and high halves
    if (half <= 9007) both(half * 10000, 12345679);  // first block's high half
  }
  std::uint64_t power = 1;
  for (int position = 0; position < 8; ++position, power *= 10)
    for (std::uint64_t digit = 0; digit <= 9; ++digit)
      both(digit * power, 99999999 - digit * power);
  std::mt19937_64 rng(8);
  std::uniform_int_distribution<std::uint64_t> block(0, 90071991), any(0, 99999999);
  for (int k = 0; k < 1000000; ++k) both(block(rng), any(rng));
  EXPECT_EQ(compare.mismatches, 0);
}

TEST(ShortestDouble, EqualsToCharsAtNotationBoundariesAndExtremes) {
  Compare compare;
  const double lim[] = {0.0,
                        -0.0,
                        1.0,
                        -1.0,
                        std::numeric_limits<double>::min(),
                        std::numeric_limits<double>::denorm_min(),
                        std::numeric_limits<double>::max(),
                        std::numeric_limits<double>::lowest(),
                        std::numeric_limits<double>::epsilon(),
                        std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity(),
                        9007199254740992.0,
                        9007199254740993.0,
                        123456789012345678.0,
                        1.5e16,
                        0.3,
                        2.0 / 3.0};
  for (const double x : lim) compare(x);
  // Every power of ten and its two neighbours, and digit strings of each length at every
  // exponent: where "100000" becomes "1e+05" and "0.0001" becomes "1e-04".
  for (int e = -324; e <= 308; ++e) {
    const double p = std::pow(10.0, e);
    for (const double x :
         {p, std::nextafter(p, 0.0), std::nextafter(p, std::numeric_limits<double>::infinity())}) {
      compare(x);
      compare(-x);
    }
    for (const double m : {1.5, 12.5, 123.25, 1234.5, 12345.125, 1.2345678901234567}) {
      compare(m * p);
    }
  }
  for (std::int64_t n = 1; n < (std::int64_t{1} << 62); n = n * 3 + 1)
    compare(static_cast<double>(n));
  EXPECT_EQ(compare.mismatches, 0);
}

TEST(ShortestDouble, NotANumberIsPrintedAsToCharsDoes) {
  EXPECT_EQ(ours(std::numeric_limits<double>::quiet_NaN()),
            reference(std::numeric_limits<double>::quiet_NaN()));
}

// A mismatch must be seen: the comparison itself is not vacuous.
TEST(ShortestDouble, ComparisonCatchesADifferentText) {
  EXPECT_NE(ours(0.1), reference(0.1000000000000001));
  EXPECT_EQ(ours(0.1), "0.1");
  EXPECT_EQ(ours(1e5), "1e+05");
  EXPECT_EQ(ours(1e-4), "1e-04");  // five characters against six
  EXPECT_EQ(ours(1e-3), "0.001");
  EXPECT_EQ(ours(65743984798562792.0), "65743984798562792");  // exact above 2^53
  EXPECT_EQ(ours(-1.5e-7), "-1.5e-07");
  EXPECT_EQ(ours(1e100), "1e+100");
}

}  // namespace
