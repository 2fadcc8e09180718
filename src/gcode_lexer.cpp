#include "gcode_lexer.hpp"

#include <charconv>
#include <cmath>
#include <cstring>

namespace steadyfeed::gcode {

namespace {

constexpr double degrees_to_radians = 3.14159265358979323846 / 180.0;

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}
bool is_digit(char c) {
  return c >= '0' && c <= '9';
}
bool is_alpha(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
}
char to_upper(char c) {
  return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 'a' + 'A') : c;
}

// Scans [+-]digits[.digits] at text[i]. Sets end to one past the number. Returns false if
// there is no digit. The exponent form is not G-code: "X1E5" is X1 followed by E5.
bool scan_number(std::string_view text, std::size_t i, std::size_t& end, double& value) {
  const std::size_t n = text.size();
  std::size_t j = i;
  bool negative = false;
  if (j < n && (text[j] == '+' || text[j] == '-')) {
    negative = text[j] == '-';
    ++j;
  }
  const std::size_t digits_begin = j;
  std::size_t digits = 0;
  while (j < n && is_digit(text[j])) ++j, ++digits;
  if (j < n && text[j] == '.') {
    ++j;
    while (j < n && is_digit(text[j])) ++j, ++digits;
  }
  if (digits == 0) return false;
  // from_chars takes neither '+' nor a sign we already consumed; parse the magnitude.
  const auto result = std::from_chars(text.data() + digits_begin, text.data() + j, value);
  if (result.ec != std::errc() || result.ptr != text.data() + j) return false;
  if (negative) value = -value;
  end = j;
  return true;
}

class ExpressionParser {
 public:
  explicit ExpressionParser(std::string_view text) : text_(text) {}

  const char* parse_bracket(double& value) {
    skip();
    if (!eat('[')) return "expected '['";
    if (const char* e = parse_sum(value)) return e;
    skip();
    if (!eat(']')) return "expected ']' in expression";
    return nullptr;
  }
  std::size_t position() const { return i_; }

 private:
  void skip() {
    while (i_ < text_.size() && is_blank(text_[i_])) ++i_;
  }
  bool eat(char c) {
    skip();
    if (i_ < text_.size() && text_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  bool peek(char c) {
    skip();
    return i_ < text_.size() && text_[i_] == c;
  }
  bool eat_word(const char* word) {
    skip();
    const std::size_t len = std::strlen(word);
    if (i_ + len > text_.size()) return false;
    for (std::size_t k = 0; k < len; ++k)
      if (to_upper(text_[i_ + k]) != word[k]) return false;
    i_ += len;
    return true;
  }

  const char* parse_sum(double& value) {
    if (const char* e = parse_product(value)) return e;
    for (;;) {
      double rhs = 0.0;
      if (eat('+')) {
        if (const char* e = parse_product(rhs)) return e;
        value += rhs;
      } else if (eat('-')) {
        if (const char* e = parse_product(rhs)) return e;
        value -= rhs;
      } else {
        return nullptr;
      }
    }
  }
  const char* parse_product(double& value) {
    if (const char* e = parse_power(value)) return e;
    for (;;) {
      double rhs = 0.0;
      skip();
      if (i_ + 1 < text_.size() && text_[i_] == '*' && text_[i_ + 1] == '*') return nullptr;
      if (eat('*')) {
        if (const char* e = parse_power(rhs)) return e;
        value *= rhs;
      } else if (eat('/')) {
        if (const char* e = parse_power(rhs)) return e;
        if (rhs == 0.0) return "division by zero in expression";
        value /= rhs;
      } else if (eat_word("MOD")) {
        if (const char* e = parse_power(rhs)) return e;
        if (rhs == 0.0) return "division by zero in expression";
        value = std::fmod(value, rhs);
      } else {
        return nullptr;
      }
    }
  }
  const char* parse_power(double& value) {
    if (const char* e = parse_unary(value)) return e;
    for (;;) {
      skip();
      if (i_ + 1 < text_.size() && text_[i_] == '*' && text_[i_ + 1] == '*') {
        i_ += 2;
        double rhs = 0.0;
        if (const char* e = parse_unary(rhs)) return e;
        value = std::pow(value, rhs);
      } else {
        return nullptr;
      }
    }
  }
  const char* parse_unary(double& value) {
    if (eat('-')) {
      if (const char* e = parse_unary(value)) return e;
      value = -value;
      return nullptr;
    }
    if (eat('+')) return parse_unary(value);
    return parse_primary(value);
  }
  const char* parse_primary(double& value) {
    skip();
    if (i_ >= text_.size()) return "unexpected end of expression";
    const char c = text_[i_];
    if (c == '#') return "parameters ('#') cannot be evaluated";
    if (c == '[') return parse_bracket(value);
    if (is_digit(c) || c == '.') {
      std::size_t end = 0;
      if (!scan_number(text_, i_, end, value)) return "not a number in expression";
      i_ = end;
      return nullptr;
    }
    if (!is_alpha(c)) return "unexpected character in expression";
    struct Function {
      const char* name;
      double (*apply)(double);
    };
    static constexpr Function functions[] = {
        {"SQRT", [](double x) { return std::sqrt(x); }},
        {"ABS", [](double x) { return std::abs(x); }},
        {"SIN", [](double x) { return std::sin(x * degrees_to_radians); }},
        {"COS", [](double x) { return std::cos(x * degrees_to_radians); }},
        {"TAN", [](double x) { return std::tan(x * degrees_to_radians); }},
        {"ASIN", [](double x) { return std::asin(x) / degrees_to_radians; }},
        {"ACOS", [](double x) { return std::acos(x) / degrees_to_radians; }},
        {"EXP", [](double x) { return std::exp(x); }},
        {"LN", [](double x) { return std::log(x); }},
        {"ROUND", [](double x) { return std::round(x); }},
        {"FIX", [](double x) { return std::floor(x); }},
        {"FUP", [](double x) { return std::ceil(x); }},
    };
    if (eat_word("ATAN")) {
      double y = 0.0;
      double x = 0.0;
      if (const char* e = parse_bracket(y)) return e;
      if (!eat('/')) return "expected '/' in ATAN";
      if (const char* e = parse_bracket(x)) return e;
      value = std::atan2(y, x) / degrees_to_radians;
      return nullptr;
    }
    for (const Function& f : functions) {
      const std::size_t saved = i_;
      if (eat_word(f.name) && peek('[')) {
        double argument = 0.0;
        if (const char* e = parse_bracket(argument)) return e;
        value = f.apply(argument);
        if (!std::isfinite(value)) return "expression is not finite";
        return nullptr;
      }
      i_ = saved;
    }
    return "unknown function in expression";
  }

  std::string_view text_;
  std::size_t i_ = 0;
};

void set_problem(LexedLine& out, const char* message, std::size_t begin, std::size_t end) {
  if (out.problem != nullptr) return;
  out.problem = message;
  out.problem_column = static_cast<std::uint32_t>(begin + 1);
  out.problem_length = static_cast<std::uint32_t>(end > begin ? end - begin : 1);
}

// End of the token starting at i, for error text: up to the next blank or letter after i.
std::size_t token_end(std::string_view line, std::size_t i) {
  std::size_t j = i + 1;
  while (j < line.size() && !is_blank(line[j]) && !is_alpha(line[j]) && line[j] != ';' &&
         line[j] != '(')
    ++j;
  return j;
}

// Klipper's extended commands are words, not letter and number: "GET_POSITION", "DICTIONARY".
bool is_extended_command(std::string_view line, std::size_t i, std::size_t& end) {
  const std::size_t n = line.size();
  if (i + 1 >= n || !(is_alpha(line[i + 1]) || line[i + 1] == '_')) return false;
  std::size_t j = i;
  bool underscore = false;
  bool upper = true;
  while (j < n && (is_alpha(line[j]) || is_digit(line[j]) || line[j] == '_')) {
    underscore = underscore || line[j] == '_';
    upper = upper && !(line[j] >= 'a' && line[j] <= 'z');
    ++j;
  }
  end = j;
  return underscore || (upper && j - i >= 4);
}

bool takes_text(std::int32_t m_code10) {
  // Marlin's display and file-name commands take the rest of the line as text.
  switch (m_code10) {
    case 230:
    case 280:
    case 320:
    case 330:
    case 360:
    case 1170:
    case 1180:
    case 9280:
      return true;
    default:
      return false;
  }
}

// Every field of `out` as for an empty line; the parameter values and columns stay, as they mean
// nothing while their state is absent.
void clear(LexedLine& out) {
  out.state.fill(WordState::absent);
  out.command_count = 0;
  out.word_count = 0;
  out.program_marker = false;
  out.parameter_line = false;
  out.o_word = false;
  out.unclosed_comment = false;
  out.checksum_present = false;
  out.checksum_ok = true;
  out.checksum_column = 0;
  out.problem = nullptr;
  out.problem_column = 0;
  out.problem_length = 0;
}

// The first character after leading blanks and a block delete '/' (the switch is off, so the
// line runs).
std::size_t line_start(std::string_view line) {
  const std::size_t n = line.size();
  std::size_t i = 0;
  while (i < n && is_blank(line[i])) ++i;
  if (i < n && line[i] == '/') ++i;
  while (i < n && is_blank(line[i])) ++i;
  return i;
}

// Past the '(' comment at line[i]; an unclosed one runs to the end of the line.
std::size_t skip_comment(std::string_view line, std::size_t i, LexedLine& out) {
  const std::size_t n = line.size();
  const void* close = std::memchr(line.data() + i + 1, ')', n - i - 1);
  if (close == nullptr) {
    out.unclosed_comment = true;
    return n;
  }
  return static_cast<std::size_t>(static_cast<const char*>(close) - line.data()) + 1;
}

// Past the quoted text at line[i] (Klipper's and Marlin's string arguments), to the end of the
// line when it is not closed.
std::size_t skip_quoted(std::string_view line, std::size_t i) {
  const std::size_t n = line.size();
  const void* close = std::memchr(line.data() + i + 1, '"', n - i - 1);
  return close == nullptr
             ? n
             : static_cast<std::size_t>(static_cast<const char*>(close) - line.data()) + 1;
}

// Checks the '*' checksum at line[i] (RepRap: the XOR of every byte before it, up to four
// digits after it) and returns the position after it.
std::size_t read_checksum(std::string_view line, std::size_t i, LexedLine& out) {
  const std::size_t n = line.size();
  unsigned sum = 0;
  for (std::size_t k = 0; k < i; ++k) sum ^= static_cast<unsigned char>(line[k]);
  out.checksum_present = true;
  out.checksum_column = static_cast<std::uint32_t>(i + 1);
  std::size_t j = i + 1;
  while (j < n && is_blank(line[j])) ++j;
  std::size_t k = j;
  unsigned given = 0;
  while (k < n && is_digit(line[k]) && k - j < 4) given = given * 10 + (line[k++] - '0');
  out.checksum_ok = k > j && given == sum;
  return k > j ? k : i + 1;
}

// The value after a word's letter.
struct WordValue {
  double value = 0.0;                     // the number, when state is value
  WordState state = WordState::no_value;  // what was seen
  std::size_t end = 0;                    // one past the value's text
};

// Reads the value starting at line[i] of the word whose letter is at line[word_begin]: a
// bracketed expression, a '#' parameter (not evaluated: the rest of the line is skipped) or a
// number, or nothing.
WordValue read_word_value(std::string_view line, std::size_t word_begin, std::size_t i,
                          LexedLine& out) {
  const std::size_t n = line.size();
  WordValue v;
  v.end = i;
  if (i < n && line[i] == '[') {
    std::size_t used = 0;
    const char* error = evaluate_expression(line.substr(i), v.value, used);
    if (error == nullptr) {
      v.state = WordState::value;
      v.end = i + used;
    } else {
      v.state = WordState::unevaluable;
      set_problem(out, error, word_begin, i + used + 1 <= n ? i + used + 1 : n);
      // The rest of an expression we could not read is not more words.
      const std::size_t close = line.find(']', i + used);
      v.end = close == std::string_view::npos ? n : close + 1;
    }
  } else if (i < n && line[i] == '#') {
    v.state = WordState::unevaluable;
    set_problem(out, "parameters ('#') cannot be evaluated", word_begin, token_end(line, i));
    v.end = n;
  } else {
    std::size_t end = 0;
    if (scan_number(line, i, end, v.value)) {
      v.state = WordState::value;
      if (end < n && (is_digit(line[end]) || line[end] == '.')) {
        set_problem(out, "malformed number", word_begin, token_end(line, end));
        v.state = WordState::unevaluable;
        end = token_end(line, end);
      }
      v.end = end;
    } else if (i < n && (line[i] == '+' || line[i] == '-' || line[i] == '.')) {
      set_problem(out, "malformed number", word_begin, token_end(line, i));
      v.state = WordState::unevaluable;
      v.end = token_end(line, i);
    }
  }
  return v;
}

// Stores the word `letter` `v` that starts at word_begin: a command (G, M, T), a line number
// (ignored) or a parameter. Returns where lexing goes on, the line's end after an M code that
// takes the rest of the line as text.
std::size_t store_word(std::string_view line, char letter, std::size_t word_begin,
                       const WordValue& v, LexedLine& out) {
  if (letter == 'G' || letter == 'M' || letter == 'T') {
    if (v.state != WordState::value) {
      set_problem(out, "command letter without a number", word_begin, v.end);
      return v.end;
    }
    if (out.command_count < LexedLine::max_commands)
      out.commands[out.command_count++] = {letter,
                                           static_cast<std::int32_t>(std::lround(v.value * 10.0)),
                                           static_cast<std::uint32_t>(word_begin + 1),
                                           static_cast<std::uint32_t>(v.end - word_begin)};
    if (letter == 'M' && takes_text(out.commands[out.command_count - 1].code10)) return line.size();
    return v.end;
  }
  if (letter == 'N') return v.end;  // line numbers carry no meaning for the path
  const int index = letter - 'A';
  if (v.state == WordState::no_value)
    set_problem(out, "letter without a number", word_begin, word_begin + 1);
  out.state[index] = v.state;
  out.value[index] = v.value;
  out.column[index] = static_cast<std::uint32_t>(word_begin + 1);
  return v.end;
}

// Lexes the word whose letter is at line[i] and returns the position after it; the line's end
// after a word that ends lexing (an extended command, an O word).
std::size_t lex_word(std::string_view line, std::size_t i, LexedLine& out) {
  const std::size_t n = line.size();
  const char letter = to_upper(line[i]);
  const std::size_t word_begin = i;
  if (out.word_count == 0 || (out.command_count == 0 && letter != 'N')) {
    std::size_t end = 0;
    if (is_extended_command(line, i, end)) {
      if (out.command_count < LexedLine::max_commands)
        out.commands[out.command_count++] = {'@', 0, static_cast<std::uint32_t>(i + 1),
                                             static_cast<std::uint32_t>(end - i)};
      ++out.word_count;
      return n;
    }
  }
  if (letter == 'O' && out.command_count == 0) {
    out.o_word = true;
    ++out.word_count;
    return n;
  }
  ++out.word_count;
  ++i;
  while (i < n && (line[i] == ' ' || line[i] == '\t')) ++i;
  return store_word(line, letter, word_begin, read_word_value(line, word_begin, i, out), out);
}

// Lexes what starts at line[i] (blank, comment, checksum, parameter, quoted text or word) and
// returns the position after it; the line's end when nothing after it is words.
std::size_t lex_token(std::string_view line, std::size_t i, LexedLine& out) {
  const std::size_t n = line.size();
  const char c = line[i];
  if (is_blank(c)) return i + 1;
  if (c == ';') return n;
  if (c == '(') return skip_comment(line, i, out);
  if (c == '*') return read_checksum(line, i, out);
  if (c == '#') {
    if (out.word_count == 0)
      out.parameter_line = true;
    else
      set_problem(out, "parameters ('#') cannot be evaluated", i, token_end(line, i));
    return n;
  }
  if (c == '"') return skip_quoted(line, i);
  if (!is_alpha(c)) {
    set_problem(out, "unexpected character", i, token_end(line, i));
    return i + 1;
  }
  return lex_word(line, i, out);
}

}  // namespace

const char* evaluate_expression(std::string_view text, double& value, std::size_t& used) {
  ExpressionParser parser(text);
  const char* error = parser.parse_bracket(value);
  used = parser.position();
  if (error == nullptr && !std::isfinite(value)) return "expression is not finite";
  return error;
}

void lex_line(std::string_view line, LexedLine& out) {
  clear(out);
  std::size_t i = line_start(line);
  if (i < line.size() && line[i] == '%') {
    out.program_marker = true;
    return;
  }
  while (i < line.size()) i = lex_token(line, i, out);
}

}  // namespace steadyfeed::gcode
