#pragma once
// Printing a double in the fewest characters that read back to the same double: the bytes
// std::to_chars(first, last, value) writes, in a third less time (Dragonbox digits from fmt).

#include <cstddef>

namespace steadyfeed {

// Longest text write_shortest() produces [bytes]: sign, 17 digits, point, "e-" and 3 digits.
constexpr std::size_t shortest_double_max = 24;
// Bytes write_shortest() may write at `out`, past the text too: fixed-size copies are cheaper
// than copies of the text's length [bytes].
constexpr std::size_t shortest_double_room = 48;

// Writes `value` at `out` exactly as std::to_chars(out, out + 32, value) does: the shortest
// digits that round-trip, in fixed or scientific notation, whichever is shorter (fixed on a
// tie); returns one past the last character, at most shortest_double_max bytes from `out`.
// `out` must have shortest_double_room writable bytes; past the text is scratch. No terminator.
char* write_shortest(char* out, double value) noexcept;

}  // namespace steadyfeed
