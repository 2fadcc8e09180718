#pragma once
// How every fuzz target reports a finding: one line on stderr naming the target and what broke,
// then a trap, which libFuzzer records as a crash and saves the input of.

#include <cstdio>
#include <string>

namespace steadyfeed::fuzz {

// The name the messages give; each fuzz target defines it.
extern const char* const target_name;

// Reports `what` and stops the process.
[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "%s finding: %s\n", target_name, what.c_str());
  __builtin_trap();
}

// A finding unless `ok` (the const char* form builds no string while the check passes).
inline void require(bool ok, const char* what) {
  if (!ok) finding(what);
}
inline void require(bool ok, const std::string& what) {
  if (!ok) finding(what);
}

}  // namespace steadyfeed::fuzz
