#pragma once
// Klipper's printer.cfg file syntax (private to steadyfeed::io): Python's configparser as
// Klipper's configfile.py drives it, with [include] and the SAVE_CONFIG block.

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "steadyfeed/plan/error.hpp"

namespace steadyfeed::klipper {

// One option as finally given: value lines (continuations included) and where it was written.
struct Option {
  std::string value;      // lines joined by '\n', trailing white space removed
  std::string file;       // file name as opened (include paths joined to the includer's dir)
  std::size_t line = 0;   // 1-based line of the option name
  std::string name;       // the option name as written (Klipper compares it in lower case)
  bool autosave = false;  // from the SAVE_CONFIG block
};

// A section: its options by lower-case name, and where its first header is.
struct Section {
  std::map<std::string, Option> options;
  std::string file;      // where the first header naming it is
  std::size_t line = 0;  // that header's line
};

// A SAVE_CONFIG option that Klipper comments out because the regular text also gives it.
struct IgnoredSaved {
  std::string section;  // the section name as written
  Option saved;         // the block's option, not applied
  Option regular;       // the option above the block (or in an include), which holds
};

// Every section by name as written (Klipper's section names are case-sensitive).
struct Ini {
  std::map<std::string, Section> sections;
  std::string main_file;                    // the file given by the user
  std::vector<IgnoredSaved> ignored_saved;  // in the order of the block

  // The section, or null.
  const Section* section(const std::string& name) const;
  // The option (name in lower case) of a section, or null.
  const Option* option(const std::string& section, const std::string& name) const;
  // A section whose name equals `name` but for case, for hints; empty if none.
  std::string other_case(const std::string& name) const;
};

// Reads `path`, its includes and its SAVE_CONFIG block. Throws Error(config) with file and line:
// a file that cannot be read, a missing include, a recursive include, a line outside any
// section, a line without ':' or '=', an empty option name, an altered SAVE_CONFIG block (a
// blank line inside it included). A saved option that the regular text also gives is not
// applied, as in Klipper, and is listed in ignored_saved.
Ini read_ini(const std::string& path);

}  // namespace steadyfeed::klipper
