// Klipper printer.cfg -> machine settings. The option names, defaults and checks are those of
// Klipper's Config_Reference ([printer] and the linear delta and cartesian sections).

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>

#include "klipper_ini.hpp"
#include "steadyfeed/io/machine_import.hpp"

namespace steadyfeed {

namespace {

using klipper::Ini;
using klipper::Option;

// Klipper slows delta moves whose tower speed exceeds SLOW_RATIO times the XY speed and refuses
// XY positions where it would exceed 4 * SLOW_RATIO (klippy/kinematics/delta.py) [-].
constexpr double kSlowRatio = 3.0;

std::string number_text(double x) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

std::string list_text(double a, double b, double c) {
  return "[" + number_text(a) + ", " + number_text(b) + ", " + number_text(c) + "]";
}

// A number read from the file, or a default when the option is absent.
struct Number {
  double value = 0;
  const Option* option = nullptr;  // null: the default was used
  std::string section;             // where it is (or would be) given
  std::string name;
};

// Limits Klipper puts on an option: above (exclusive) and maxval (inclusive).
struct Bounds {
  std::optional<double> above;
  std::optional<double> maxval;
};

// Typed access to the options with Klipper's defaults and checks; errors name file, line, key.
class Options {
 public:
  explicit Options(const Ini& ini) : ini_(ini) {}

  const Ini& ini() const { return ini_; }

  // The section must exist; a section differing only in case gets a hint.
  void require_section(const std::string& name, const std::string& why) const {
    if (ini_.section(name) != nullptr) return;
    const std::string other = ini_.other_case(name);
    std::string message = "section [" + name + "] is missing" + why;
    if (!other.empty())
      message += "; found [" + other + "], but Klipper's section names are case-sensitive";
    throw Error(ErrorKind::config, message, SourceLocation{ini_.main_file, 0, 0, ""});
  }

  Number number(const std::string& section, const std::string& name, std::optional<double> fallback,
                Bounds bounds = {}) const {
    const Option* option = ini_.option(section, name);
    if (option == nullptr) {
      if (!fallback) missing(section, name);
      return Number{*fallback, nullptr, section, name};
    }
    const double value = parse(*option, section);
    if (bounds.above && !(value > *bounds.above))
      fail(*option, section, "must be above " + number_text(*bounds.above));
    if (bounds.maxval && !(value <= *bounds.maxval))
      fail(*option, section, "must be at most " + number_text(*bounds.maxval));
    return Number{value, option, section, name};
  }

  std::optional<std::string> text(const std::string& section, const std::string& name) const {
    const Option* option = ini_.option(section, name);
    if (option == nullptr) return std::nullopt;
    return option->value;
  }

  [[noreturn]] void missing(const std::string& section, const std::string& name) const {
    const klipper::Section* s = ini_.section(section);
    throw Error(ErrorKind::config, "[" + section + "] " + name + ": required option is missing",
                SourceLocation{s ? s->file : ini_.main_file, s ? s->line : 0, 0, name});
  }

  [[noreturn]] void fail(const Option& option, const std::string& section,
                         const std::string& what) const {
    throw Error(ErrorKind::config,
                "[" + section + "] " + option.name + " " + what + ", got '" + option.value + "'",
                where(option));
  }

  static SourceLocation where(const Option& option) {
    return SourceLocation{option.file, option.line, 0, option.name};
  }

  // "printer.cfg:67 [printer] delta_radius", marked when it comes from the SAVE_CONFIG block.
  static std::string source(const Option& option, const std::string& section) {
    return option.file + ":" + std::to_string(option.line) + " [" + section + "] " + option.name +
           (option.autosave ? " (SAVE_CONFIG)" : "");
  }

  std::string source(const Number& n, const std::string& default_text) const {
    if (n.option != nullptr) return source(*n.option, n.section);
    return ini_.main_file + " [" + n.section + "] " + n.name + " absent: " + default_text;
  }

 private:
  // Python's float(): white space around a decimal or exponent number; we also refuse inf/nan.
  double parse(const Option& option, const std::string& section) const {
    const std::string& text = option.value;
    const std::size_t first = text.find_first_not_of(" \t\n");
    const std::size_t last = text.find_last_not_of(" \t\n");
    double value = 0;
    if (first == std::string::npos) fail(option, section, "needs a number");
    const char* begin = text.data() + first + (text[first] == '+' ? 1 : 0);
    const char* end = text.data() + last + 1;
    const auto result = std::from_chars(begin, end, value);
    if (result.ec != std::errc() || result.ptr != end || !std::isfinite(value))
      fail(option, section, "needs a finite number");
    return value;
  }

  const Ini& ini_;
};

// Where each setting came from is one string; a tower list joins the three towers' sources.
std::string tower_sources(const Options& o, const Number (&n)[3], const std::string& fallback,
                          const char* labels = "ABC") {
  if (n[0].option == nullptr && n[1].option == nullptr && n[2].option == nullptr)
    return o.ini().main_file + " [" + n[0].section + "], [" + n[1].section + "], [" + n[2].section +
           "] " + n[0].name + " absent: " + fallback;
  std::string out;
  for (int i = 0; i < 3; ++i)
    out += std::string(i ? "; " : "") + labels[i] + ": " + o.source(n[i], fallback);
  return out;
}

void add(MachineImport& out, const std::string& key, const std::string& value,
         const SourceLocation& where, const std::string& source) {
  out.settings.push_back(ImportedSetting{key, value, where, source});
}

SourceLocation where_of(const Options& o, const Number& n) {
  if (n.option != nullptr) return Options::where(*n.option);
  return SourceLocation{o.ini().main_file, 0, 0, n.name};
}

// Half the smallest step of the three towers [mm]; 0 when the file does not say.
double half_min_step(const Options& o) {
  double smallest = std::numeric_limits<double>::infinity();
  for (const char* section : {"stepper_a", "stepper_b", "stepper_c"}) {
    const Option* rotation = o.ini().option(section, "rotation_distance");
    const Option* micro = o.ini().option(section, "microsteps");
    if (rotation == nullptr || micro == nullptr) return 0.0;
    const double full = o.number(section, "full_steps_per_rotation", 200.0, {0.0, {}}).value;
    const double step = o.number(section, "rotation_distance", {}, {0.0, {}}).value /
                        (full * o.number(section, "microsteps", {}, {0.0, {}}).value);
    smallest = std::min(smallest, step);
  }
  return 0.5 * smallest;
}

// The limits shared by both kinematics.
struct Limits {
  Number velocity, accel, z_velocity, z_accel;
};

Limits read_limits(const Options& o) {
  Limits l;
  l.velocity = o.number("printer", "max_velocity", {}, {0.0, {}});
  l.accel = o.number("printer", "max_accel", {}, {0.0, {}});
  l.z_velocity = o.number("printer", "max_z_velocity", l.velocity.value, {0.0, l.velocity.value});
  l.z_accel = o.number("printer", "max_z_accel", l.accel.value, {0.0, l.accel.value});
  return l;
}

// Klipper's delta (delta.py) bounds the tool: max_velocity and max_accel every move, and
// max_z_velocity a move's Z component (speed <= max_z_velocity * length / |dz|). Our delta model
// enforces per-carriage limits only. A vertical move drives every carriage at the tool's z
// speed, so max_z_velocity, and max_z_accel (default max_accel), become the carriage limits;
// max_velocity/max_accel are recorded as machine.max_speed/max_acceleration, not enforced.
void read_delta_limits(const Options& o, MachineImport& out) {
  const Limits l = read_limits(o);
  add(out, "machine.max_joint_velocity", number_text(l.z_velocity.value), where_of(o, l.z_velocity),
      o.source(l.z_velocity, "Klipper's default, max_velocity"));
  add(out, "machine.max_joint_acceleration", number_text(l.z_accel.value), where_of(o, l.z_accel),
      o.source(l.z_accel, "Klipper's default, max_accel"));
  add(out, "machine.max_speed", number_text(l.velocity.value), where_of(o, l.velocity),
      o.source(l.velocity, ""));
  add(out, "machine.max_acceleration", number_text(l.accel.value), where_of(o, l.accel),
      o.source(l.accel, ""));
  // Klipper moves at max_accel until the file's first M204.
  add(out, "planner.acceleration", number_text(l.accel.value), where_of(o, l.accel),
      o.source(l.accel, ""));
  out.notes.push_back(
      "delta: each carriage is held to machine.max_joint_velocity = max_z_velocity and "
      "machine.max_joint_acceleration = max_z_accel (default max_accel); Klipper's tool limits "
      "max_velocity/max_accel (machine.max_speed/max_acceleration) are not enforced. Stricter "
      "than Klipper where a carriage outruns the tool (XY moves toward a tower, which Klipper "
      "allows up to max_velocity) and for a Z move's acceleration (Klipper caps only its "
      "speed); looser where the carriages lag (near the centre the tool may exceed "
      "max_velocity/max_accel)");
}

// Klipper's cartesian.py caps a move with Z by max_z_velocity and max_z_accel, each times
// length / |dz|; our Cartesian model bounds the tool only, so a lower Z limit is not enforced.
void note_cartesian_z(const Options& o, const Number& z, const Number& tool, MachineImport& out) {
  if (z.option == nullptr || !(z.value < tool.value)) return;
  out.notes.push_back(o.source(z, "") + " = " + number_text(z.value) +
                      " is not enforced: " + "the Cartesian model bounds the tool only (" +
                      tool.name + " = " + number_text(tool.value) +
                      "), so a move with Z may exceed Klipper's cap " + "on its Z component");
}

// Klipper has no minimum arm angle: our default of 20 deg would cut the workspace below
// Klipper's, so 0, the least LinearDelta accepts (arms within 1e-3 mm of flat still count as
// too flat, see LinearDelta::height_floor).
void add_min_arm_angle(const Options& o, MachineImport& out) {
  const std::string& file = o.ini().main_file;
  add(out, "machine.min_arm_angle", "0", SourceLocation{file, 0, 0, ""},
      file + ": Klipper has no minimum arm angle; 0 keeps its workspace");
  out.notes.push_back(file +
                      ": machine.min_arm_angle is 0 as Klipper has no such limit; set it "
                      "(e.g. --set machine.min_arm_angle=20) to keep the arms off flat");
}

// Per tower A, B, C: the option of stepper_a/b/c, stepper_b and c defaulting to stepper_a's
// value for arm_length and position_endstop as Klipper does.
void read_towers(const Options& o, const std::string& name, std::optional<double> fallback_a,
                 Bounds bounds, Number (&n)[3], bool inherit) {
  static const char* const sections[3] = {"stepper_a", "stepper_b", "stepper_c"};
  static const double angles[3] = {210.0, 330.0, 90.0};
  for (int i = 0; i < 3; ++i) {
    std::optional<double> fallback = fallback_a;
    if (name == "angle") fallback = angles[i];
    if (i > 0 && inherit) fallback = n[0].value;
    n[i] = o.number(sections[i], name, fallback, bounds);
  }
}

// print_radius as Klipper applies it (its "max build radius"): the option, the shortest arm's
// reach past the centre, and the radius where a tower would move 4 * SLOW_RATIO times faster
// than the tool; minimum_z_position at most the lowest position_endstop.
void read_delta_workspace(const Options& o, MachineImport& out, double r, double min_arm,
                          const Number (&endstop)[3]) {
  const Number print_radius = o.number("printer", "print_radius", r, {0.0, {}});
  const double hs = half_min_step(o);
  const double ratio = 4 * kSlowRatio;
  const double speed_bound =
      ratio * std::sqrt(min_arm * min_arm / (ratio * ratio + 1) - hs * hs) + hs - r;
  const double effective = std::min({print_radius.value, min_arm - r, speed_bound});
  std::string source = o.source(print_radius, "Klipper's default, delta_radius");
  if (effective < print_radius.value)
    source += "; narrowed to Klipper's max build radius by the arm length and tower speed ratio";
  add(out, "machine.print_radius", number_text(effective), where_of(o, print_radius), source);
  const double max_z = std::min({endstop[0].value, endstop[1].value, endstop[2].value});
  const Number min_z = o.number("printer", "minimum_z_position", 0.0, {{}, max_z});
  add(out, "machine.minimum_z_position", number_text(min_z.value), where_of(o, min_z),
      o.source(min_z, "Klipper's default, 0"));
}

void read_delta(const Options& o, MachineImport& out) {
  for (const char* s : {"stepper_a", "stepper_b", "stepper_c"})
    o.require_section(s, " (a Klipper delta has [stepper_a], [stepper_b] and [stepper_c])");
  const Number radius = o.number("printer", "delta_radius", {}, {0.0, {}});
  const double r = radius.value;
  Number arm[3], endstop[3], angle[3];
  read_towers(o, "arm_length", {}, {r, {}}, arm, true);
  read_towers(o, "position_endstop", {}, {}, endstop, true);
  read_towers(o, "angle", {}, {}, angle, false);
  const std::string inherited = "inherited from [stepper_a] as in Klipper";
  add(out, "machine.delta_radius", number_text(r), where_of(o, radius), o.source(radius, ""));
  add(out, "machine.arm_length", number_text(arm[0].value), where_of(o, arm[0]),
      o.source(arm[0], ""));
  add(out, "machine.arm_length_trim",
      list_text(0.0, arm[1].value - arm[0].value, arm[2].value - arm[0].value), where_of(o, arm[0]),
      tower_sources(o, arm, inherited));
  add(out, "machine.tower_angles", list_text(angle[0].value, angle[1].value, angle[2].value),
      where_of(o, angle[0]), tower_sources(o, angle, "Klipper's default"));
  const std::string none = o.ini().main_file + ": Klipper has no such setting";
  const SourceLocation file{o.ini().main_file, 0, 0, ""};
  for (const char* key :
       {"machine.tower_angle_trim", "machine.tower_radius_trim", "machine.carriage_offsets"})
    add(out, key, "[0, 0, 0]", file, none);
  add(out, "machine.position_endstop",
      list_text(endstop[0].value, endstop[1].value, endstop[2].value), where_of(o, endstop[0]),
      tower_sources(o, endstop, inherited));
  add(out, "machine.home_position", "null", file,
      o.ini().main_file + ": derived: where all carriages are at their endstops, as Klipper's G28");
  add_min_arm_angle(o, out);
  // The carriages cannot pass their endstops: the highest of them bounds every carriage.
  double top = -std::numeric_limits<double>::infinity(), min_arm = arm[0].value;
  for (int i = 0; i < 3; ++i) {
    top = std::max(top, endstop[i].value + std::sqrt(arm[i].value * arm[i].value - r * r));
    min_arm = std::min(min_arm, arm[i].value);
  }
  add(out, "machine.carriage_max", number_text(top), where_of(o, endstop[0]),
      o.ini().main_file +
          ": derived: the highest carriage at its endstop, position_endstop + "
          "sqrt(arm_length^2 - delta_radius^2)");
  read_delta_workspace(o, out, r, min_arm, endstop);
  read_delta_limits(o, out);
}

// Cartesian: the tool limits, each axis's travel, and the home position from each axis's
// position_endstop.
void read_cartesian(const Options& o, MachineImport& out) {
  Number endstop[3], low[3], high[3];
  const char* const sections[3] = {"stepper_x", "stepper_y", "stepper_z"};
  for (int i = 0; i < 3; ++i) {
    o.require_section(sections[i],
                      " (a Klipper cartesian machine has [stepper_x], [stepper_y] "
                      "and [stepper_z])");
    low[i] = o.number(sections[i], "position_min", 0.0);
    high[i] = o.number(sections[i], "position_max", {});
    // Klipper: position_endstop within position_min..position_max.
    endstop[i] = o.number(sections[i], "position_endstop", {}, {{}, high[i].value});
    if (endstop[i].value < low[i].value)
      o.fail(*endstop[i].option, sections[i],
             "must be at least position_min " + number_text(low[i].value));
  }
  add(out, "machine.position_min", list_text(low[0].value, low[1].value, low[2].value),
      where_of(o, low[0]), tower_sources(o, low, "Klipper's default, 0", "XYZ"));
  add(out, "machine.position_max", list_text(high[0].value, high[1].value, high[2].value),
      where_of(o, high[0]), tower_sources(o, high, "", "XYZ"));
  const Limits l = read_limits(o);
  add(out, "machine.max_speed", number_text(l.velocity.value), where_of(o, l.velocity),
      o.source(l.velocity, ""));
  add(out, "machine.max_acceleration", number_text(l.accel.value), where_of(o, l.accel),
      o.source(l.accel, ""));
  // Klipper moves at max_accel until the file's first M204.
  add(out, "planner.acceleration", number_text(l.accel.value), where_of(o, l.accel),
      o.source(l.accel, ""));
  note_cartesian_z(o, l.z_velocity, l.velocity, out);
  note_cartesian_z(o, l.z_accel, l.accel, out);
  add(out, "machine.home_position", list_text(endstop[0].value, endstop[1].value, endstop[2].value),
      where_of(o, endstop[0]), tower_sources(o, endstop, "", "XYZ"));
}

// Klipper logs nothing when it comments out a saved option; a silent precedence would hide why
// a calibration did not take, so each one is a note naming both lines.
void note_ignored_saved(const Ini& ini, MachineImport& out) {
  for (const klipper::IgnoredSaved& d : ini.ignored_saved)
    out.notes.push_back(Options::source(d.saved, d.section) +
                        " is not applied: " + Options::source(d.regular, d.section) +
                        " gives it too, and Klipper comments out a saved option that the "
                        "regular config or an include defines, so that value holds");
}

}  // namespace

MachineImport read_klipper_config(const std::string& path) {
  const Ini ini = klipper::read_ini(path);
  const Options o(ini);
  o.require_section("printer", "");
  const Option* kinematics = ini.option("printer", "kinematics");
  if (kinematics == nullptr) o.missing("printer", "kinematics");
  MachineImport out;
  out.format = "klipper";
  const std::string& kind = kinematics->value;
  if (kind != "delta" && kind != "cartesian")
    throw Error(ErrorKind::config,
                "[printer] kinematics '" + kind +
                    "' is not supported: steadyfeed plans for delta and cartesian machines",
                Options::where(*kinematics));
  add(out, "machine.kinematics", kind, Options::where(*kinematics),
      Options::source(*kinematics, "printer"));
  if (kind == "delta")
    read_delta(o, out);
  else
    read_cartesian(o, out);
  // The printer runs the G-code with Klipper's M204, whatever firmware the slicer wrote for.
  add(out, "gcode.m204", "klipper", SourceLocation{ini.main_file, 0, 0, ""},
      ini.main_file + ": Klipper firmware, M204 as Klipper reads it");
  note_ignored_saved(ini, out);
  return out;
}

void apply_import(Config& config, const MachineImport& machine, ConfigSources& sources) {
  for (const ImportedSetting& s : machine.settings)
    apply_setting(config, s.key, s.value, s.where, s.source, sources);
}

}  // namespace steadyfeed
