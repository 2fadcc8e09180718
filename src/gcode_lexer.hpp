#pragma once
// Line tokeniser of the G-code front end. It only splits and converts; deciding whether a
// problem matters (it does not in, say, "M84 X Y E") is the reader's job.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace steadyfeed::gcode {

// What was seen for one parameter letter on a line.
enum class WordState : std::uint8_t {
  absent,       // the letter does not occur
  value,        // letter with a number or constant expression
  no_value,     // letter with nothing after it ("M84 E")
  unevaluable,  // letter with a '#' parameter or a broken expression
};

// A command word: G, M or T with its number, or a Klipper-style extended command.
struct CommandWord {
  char letter = 'G';         // 'G', 'M', 'T', or '@' for an extended command
  std::int32_t code10 = 0;   // ten times the number: G1 -> 10, M862.3 -> 8623
  std::uint32_t column = 0;  // 1-based column of the letter
  std::uint32_t length = 0;  // characters of the word in the line
};

// One line split into words. Reused from line to line so that lexing does not allocate.
struct LexedLine {
  static constexpr std::size_t max_commands = 24;  // G/M/T words kept per line [count]

  std::array<double, 26> value{};                    // parameter value by letter (A = 0)
  std::array<std::uint32_t, 26> column{};            // 1-based column of each parameter letter
  std::array<WordState, 26> state{};                 // what was seen for each letter
  std::array<CommandWord, max_commands> commands{};  // commands in line order
  std::size_t command_count = 0;                     // used entries of commands
  std::size_t word_count = 0;                        // words of any kind, N words included
  bool program_marker = false;                       // the line is a '%' marker
  bool parameter_line = false;                       // starts with '#': an RS274NGC parameter line
  bool o_word = false;                               // starts with an O word: flow control
  bool unclosed_comment = false;                     // a '(' without ')' ended the line
  bool checksum_present = false;                     // a '*' checksum was seen
  bool checksum_ok = true;                           // the checksum matched (or was absent)
  std::uint32_t checksum_column = 0;                 // 1-based column of '*'
  // The first problem that makes the line malformed if it is a motion or modal-state line.
  const char* problem = nullptr;     // message, nullptr if none
  std::uint32_t problem_column = 0;  // 1-based column
  std::uint32_t problem_length = 0;  // length of the offending text

  // Whether a parameter letter occurs. letter is upper case.
  bool has(char letter) const { return state[letter - 'A'] != WordState::absent; }
  // The value of a parameter letter (meaningful only if state is WordState::value).
  double get(char letter) const { return value[letter - 'A']; }
};

// Splits line (without line end) into words. Never throws.
void lex_line(std::string_view line, LexedLine& out);

// Evaluates an RS274NGC bracketed constant expression starting at text[0] == '['. On success
// stores the value and the characters used and returns nullptr; otherwise returns a message.
const char* evaluate_expression(std::string_view text, double& value, std::size_t& used);

}  // namespace steadyfeed::gcode
