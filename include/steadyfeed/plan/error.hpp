#pragma once
// Planning-time errors. Never thrown on the per-tick path.

#include <cstddef>
#include <stdexcept>
#include <string>

namespace steadyfeed {

// What kind of input an error is about; the CLI maps these to exit codes.
enum class ErrorKind {
  usage,       // command-line misuse
  config,      // configuration value or file
  input,       // G-code, point list or polyline content
  workspace,   // a point the machine cannot reach
  infeasible,  // a limit that would be exceeded (strict mode)
};

// Where in an input file a problem was found. Zero means "unknown".
struct SourceLocation {
  std::string file;        // file name as given by the user, may be empty
  std::size_t line = 0;    // 1-based line number
  std::size_t column = 0;  // 1-based column
  std::string text;        // the offending text, may be empty
};

// The exception every planning-time function throws. what() is a complete message of the form
// "file:line:column: message (near 'text')".
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message, SourceLocation where = {})
      : std::runtime_error(format(message, where)),
        kind_(kind),
        message_(message),
        where_(std::move(where)) {}

  // The category, for exit codes and tests.
  ErrorKind kind() const noexcept { return kind_; }
  // The message without location prefix.
  const std::string& message() const noexcept { return message_; }
  // Where the problem is.
  const SourceLocation& where() const noexcept { return where_; }

 private:
  static std::string format(const std::string& message, const SourceLocation& where) {
    std::string out;
    if (!where.file.empty()) out += where.file + ":";
    if (where.line != 0) out += std::to_string(where.line) + ":";
    if (where.column != 0) out += std::to_string(where.column) + ":";
    if (!out.empty()) out += " ";
    out += message;
    if (!where.text.empty()) out += " (near '" + where.text + "')";
    return out;
  }

  ErrorKind kind_;
  std::string message_;
  SourceLocation where_;
};

}  // namespace steadyfeed
