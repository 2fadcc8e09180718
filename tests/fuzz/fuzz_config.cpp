// libFuzzer target for configuration loading.
//
// Input: the whole text is YAML for load_config_string(); its first line (up to the first '\n')
// is also a `--set` assignment for apply_override() on default_config().
//
// Findings (trap): any exception other than steadyfeed::Error(ErrorKind::config); a loaded Config
// that validate_config() rejects; a Config whose to_yaml() does not load back to an equal Config,
// or whose flatten() values, applied as overrides, do not rebuild it.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "fuzz_finding.hpp"
#include "steadyfeed/io/config.hpp"
#include "steadyfeed/plan/error.hpp"

const char* const steadyfeed::fuzz::target_name = "fuzz_config";

namespace {

using steadyfeed::fuzz::finding;
using steadyfeed::fuzz::require;

using steadyfeed::Config;

// Runs `action`; returns false if it threw a config Error, traps on anything else.
template <typename Action>
bool attempt(const char* name, Action&& action) {
  try {
    action();
    return true;
  } catch (const steadyfeed::Error& e) {
    if (e.kind() != steadyfeed::ErrorKind::config)
      finding(std::string(name) + " threw an Error that is not ErrorKind::config: " + e.what());
    return false;
  } catch (const std::exception& e) {
    finding(std::string(name) + " threw a non-Error exception: " + e.what());
  } catch (...) {
    finding(std::string(name) + " threw a non-std exception");
  }
}

// What every accepted Config must satisfy.
void check_accepted(const Config& config, const char* origin) {
  if (!attempt("validate_config", [&] { steadyfeed::validate_config(config); }))
    finding(std::string("validate_config rejects a Config accepted by ") + origin);

  std::string yaml;
  require(attempt("to_yaml", [&] { yaml = steadyfeed::to_yaml(config); }), "to_yaml threw");
  Config back;
  if (!attempt("load_config_string",
               [&] { back = steadyfeed::load_config_string(yaml, "<to_yaml>"); }))
    finding(std::string("to_yaml output does not load:\n") + yaml);
  require(back == config, std::string("to_yaml does not round-trip:\n") + yaml);

  std::vector<std::pair<std::string, std::string>> flat;
  require(attempt("flatten", [&] { flat = steadyfeed::flatten(config); }), "flatten threw");
  const std::vector<std::string> keys = steadyfeed::config_keys();
  require(flat.size() == keys.size(), "flatten and config_keys differ in size");
  Config rebuilt = steadyfeed::default_config();
  for (std::size_t i = 0; i < flat.size(); ++i) {
    require(flat[i].first == keys[i], "flatten is not in config_keys order at " + keys[i]);
    if (flat[i].second == "null") continue;  // the inactive one of blend delta/tolerance
    const std::string assignment = flat[i].first + "=" + flat[i].second;
    if (!attempt("apply_override", [&] { steadyfeed::apply_override(rebuilt, assignment); }))
      finding("apply_override rejects flatten output '" + assignment + "'");
  }
  require(rebuilt == config, "flatten values applied as overrides do not rebuild the Config");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);

  Config loaded;
  if (attempt("load_config_string",
              [&] { loaded = steadyfeed::load_config_string(text, "<fuzz>"); }))
    check_accepted(loaded, "load_config_string");

  const std::string first_line = text.substr(0, text.find('\n'));
  Config overridden = steadyfeed::default_config();
  if (attempt("apply_override", [&] { steadyfeed::apply_override(overridden, first_line); }) &&
      attempt("validate_config", [&] { steadyfeed::validate_config(overridden); }))
    check_accepted(overridden, "apply_override");
  return 0;
}
