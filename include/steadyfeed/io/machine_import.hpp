#pragma once
// Machine configurations from a firmware's own files: Klipper's printer.cfg (klipper_config.cpp)
// and Marlin's delta settings, M665 and M666, from G-code or an M503 dump (marlin_delta.cpp).
// Each reader turns the file into settings of our keys, applied through apply_setting() so that
// the configuration table checks them and records where each came from. Planning time; throws
// steadyfeed::Error(ErrorKind::config) naming file, line and option.

#include <cstddef>
#include <istream>
#include <string>
#include <vector>

#include "steadyfeed/io/config.hpp"
#include "steadyfeed/plan/error.hpp"

namespace steadyfeed {

// One setting read from a machine file.
struct ImportedSetting {
  std::string key;       // dotted key of config_keys()
  std::string value;     // YAML scalar or flow sequence text; "null" clears an optional key
  SourceLocation where;  // file, line and option, for errors
  std::string source;    // for the report, e.g. "printer.cfg:67 [printer] delta_radius"
};

// What one machine file gave.
struct MachineImport {
  std::string format;                     // "klipper" or "marlin"
  std::vector<ImportedSetting> settings;  // in the order they are to be applied
  std::vector<std::string> notes;         // values read but not modelled, each with its place
};

// Reads a Klipper printer.cfg with its [include] files and its SAVE_CONFIG block, for
// `kinematics: delta` or `cartesian` (any other kinematics is an error naming it). Follows
// Klipper's reading: '#' comments anywhere and ';' after white space, ':' or '=' separators,
// indented continuation lines, option names in any case, section names as written, later values
// overriding earlier ones, the SAVE_CONFIG block last but without the options the regular text
// also gives (Klipper comments those out; each is a note); includes relative to the including file,
// globs sorted by name, a missing file an error unless the pattern has a wildcard. Unknown
// sections and options are ignored.
//
//   MachineImport machine = read_klipper_config("printer.cfg");
MachineImport read_klipper_config(const std::string& path);

// Reads Marlin delta settings (Marlin 2.1 letters): M665 L diagonal rod, R delta radius,
// H height, X Y Z tower angle trims, A B C diagonal rod trims (S segments per second is noted,
// not used), M666 X Y Z endstop adjustments (<= 0) and M851 Z probe offset (G28 ends at
// z = H - Z; an M665 without H is noted). Lines may carry M503's "echo:" prefix and
// ';' comments; other commands are ignored. With `stop_at_motion`, reading stops before the
// first G0/G1/G2/G3 line (a G-code file's start block) and `*first_motion_line` says where
// (0 if none). `current` supplies what the lines do not give (L, R, trims) for derived values.
MachineImport read_marlin_delta(std::istream& in, const std::string& name,
                                const MachineConfig& current, bool stop_at_motion,
                                std::size_t* first_motion_line = nullptr);

// Reads `path` as a Klipper config, or as Marlin settings when a line holds M665 or M666.
MachineImport read_machine_file(const std::string& path, const MachineConfig& current);

// Applies every setting of `machine` in order, recording its source.
void apply_import(Config& config, const MachineImport& machine, ConfigSources& sources);

}  // namespace steadyfeed
