#include "steadyfeed/io/shortest_double.hpp"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace steadyfeed {

// libstdc++'s to_chars finds the digits with Ryu and writes them two at a time down one chain of
// divisions; on planner_cli's output that was half of all CPU time. fmt's Dragonbox gives the
// same shortest, nearest digits (checked against to_chars in the tests) in less time; its entry
// point is in fmt's detail namespace (fmt 9, Debian 12's), not its stable API. The 17
// digit positions are then filled as three independent groups (a fifth fewer instructions here
// than fmt::format_int and a copy, by callgrind on planner_cli), and the text is assembled with
// copies of fixed size into `out`'s room, so nothing waits on a length; the layout is to_chars'
// own choice between %f and %e, so the bytes do not change.
namespace {

constexpr auto digit_pairs = [] {
  std::array<char, 200> t{};
  for (int i = 0; i < 100; ++i) {
    t[static_cast<std::size_t>(2 * i)] = static_cast<char>('0' + i / 10);
    t[static_cast<std::size_t>(2 * i + 1)] = static_cast<char>('0' + i % 10);
  }
  return t;
}();

constexpr auto powers_of_ten = [] {
  std::array<std::uint64_t, 18> t{};
  t[0] = 1;
  for (std::size_t i = 1; i < t.size(); ++i) t[i] = t[i - 1] * 10;
  return t;
}();

void put_two(char* p, std::uint32_t v) noexcept {
  std::memcpy(p, &digit_pairs[2 * v], 2);
}

void put_eight(char* p, std::uint32_t v) noexcept {
  const std::uint32_t high = v / 10000, low = v % 10000;
  put_two(p, high / 100);
  put_two(p + 2, high % 100);
  put_two(p + 4, low / 100);
  put_two(p + 6, low % 100);
}

// Decimal digits of v, 1 <= v < 10^17.
int digit_count(std::uint64_t v) noexcept {
  // floor(log10(2^bits)) by 1233/4096 ~ log10(2), corrected by one comparison.
  const int bits = 64 - __builtin_clzll(v);
  const int t = (bits * 1233) >> 12;
  return t - (v < powers_of_ten[static_cast<std::size_t>(t)] ? 1 : 0) + 1;
}

// Times, arc lengths and speeds of a setpoint stream are often decimals of at most three places
// (t = 20.004 s, v = 28 mm/s). For 1e-3 <= value < 1e7: if m / 1000, m the integer nearest
// 1000 value, rounds back to value, the decimal m 10^-3 reads back to it, and no other decimal with
// as few significant digits does, since two such decimals are at least 1e-3 apart while the doubles
// that round to value span less than 2e-9; so these are Dragonbox's digits, found with a
// multiplication and a division. Writes them without trailing zeros; false for anything else.
bool short_decimal(double value, std::uint64_t& digits, int& exponent) noexcept {
  if (!(value >= 1e-3 && value < 1e7)) return false;
  // Truncating 1000 value + 1/2 rounds to the nearest integer (an inline conversion, where
  // nearbyint is a library call); near a half it may pick either side, which the check catches.
  auto m = static_cast<std::uint64_t>(value * 1000 + 0.5);
  if (static_cast<double>(m) / 1000 != value) return false;
  int e = -3;
  while (m % 10 == 0) {  // m >= 1 here, so this ends
    m /= 10;
    ++e;
  }
  digits = m;
  exponent = e;
  return true;
}

}  // namespace

char* write_shortest(char* out, double value) noexcept {
  if (!std::isfinite(value) || value == 0)
    return std::to_chars(out, out + shortest_double_max, value).ptr;
  char* p = out;
  if (std::signbit(value)) {
    *p++ = '-';
    value = -value;
  }
  std::uint64_t v;  // value = v * 10^e, v without trailing zeros: the shortest digits
  int e;
  if (!short_decimal(value, v, e)) {
    const auto decimal = fmt::detail::dragonbox::to_decimal(value);
    v = decimal.significand;
    e = decimal.exponent;
  }
  const int n = digit_count(v);
  const int point = n + e;  // digits before the decimal point in fixed notation (may be <= 0)

  // All 17 positions, zero-padded, then zeros: `digits` is the n significant ones and what
  // follows it reads as trailing zeros.
  char text[17 + 32];
  text[0] = static_cast<char>('0' + v / 10000000000000000u);
  put_eight(text + 1, static_cast<std::uint32_t>(v / 100000000 % 100000000));
  put_eight(text + 9, static_cast<std::uint32_t>(v % 100000000));
  std::memset(text + 17, '0', 32);
  const char* digits = text + 17 - n;

  const int scientific_exponent = point - 1;
  int magnitude = scientific_exponent < 0 ? -scientific_exponent : scientific_exponent;
  const int scientific = n + (n > 1 ? 1 : 0) + 2 + (magnitude >= 100 ? 3 : 2);
  const int fixed = e >= 0 ? n + e : (point > 0 ? n + 1 : 2 - point + n);
  if (fixed <= scientific) {
    if (e >= 0) {
      // Below 2^53 digits * 10^e is the double's exact integer value, at most 16 characters;
      // from 2^53 on %f prints the exact value, which digits and zeros are not.
      if (value >= 9007199254740992.0)
        return std::to_chars(p, out + shortest_double_max, value).ptr;
      std::memcpy(p, digits, 16);
      return p + n + e;
    }
    if (point > 0) {  // ddd.ddd: every digit, then the fraction again one place on
      std::memcpy(p, digits, 17);
      p[point] = '.';
      std::memcpy(p + point + 1, digits + point, 17);
      return p + n + 1;
    }
    // 0.000ddd; fixed is chosen here only while the zeros after the point are at most three.
    std::memcpy(p, "0.000", 5);
    std::memcpy(p + 2 - point, digits, 17);
    return p + 2 - point + n;
  }
  // d.ddde+XX, with at least two exponent digits as printf's %e.
  p[0] = digits[0];
  p[1] = '.';
  std::memcpy(p + 2, digits + 1, 16);
  p += n > 1 ? n + 1 : 1;
  *p++ = 'e';
  *p++ = scientific_exponent < 0 ? '-' : '+';
  if (magnitude >= 100) {
    *p++ = static_cast<char>('0' + magnitude / 100);
    magnitude %= 100;
  }
  put_two(p, static_cast<std::uint32_t>(magnitude));
  return p + 2;
}

}  // namespace steadyfeed
