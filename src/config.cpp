#include "steadyfeed/io/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "steadyfeed/io/machine_setup.hpp"
#include "steadyfeed/plan/error.hpp"

namespace steadyfeed {

bool operator==(const Config& a, const Config& b) {
  return flatten(a) == flatten(b);
}

Config default_config() {
  return Config{};
}

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Where values come from: a YAML file (locations from node marks), one `--set` override, or a
// fixed place in another file (a machine file's line).
struct Origin {
  std::string file;                     // display name of the file; empty for an override
  std::string override_text;            // the `--set` text; empty for a file
  std::optional<SourceLocation> fixed;  // every error points here when set

  SourceLocation at(const YAML::Node& node) const {
    if (fixed) return *fixed;
    if (!override_text.empty()) return SourceLocation{"", 0, 0, "--set " + override_text};
    const YAML::Mark mark = node.Mark();
    SourceLocation where{file, 0, 0, node.IsScalar() ? node.Scalar() : std::string()};
    if (mark.line >= 0) where.line = static_cast<std::size_t>(mark.line) + 1;
    if (mark.column >= 0) where.column = static_cast<std::size_t>(mark.column) + 1;
    return where;
  }
};

[[noreturn]] void fail(const std::string& message, SourceLocation where) {
  throw Error(ErrorKind::config, message, std::move(where));
}

// Allowed interval of a number.
struct Range {
  double low;
  double high;
  bool low_open;
  bool high_open;

  bool contains(double x) const {
    return (low_open ? x > low : x >= low) && (high_open ? x < high : x <= high);
  }

  std::string text() const;
};

std::string number_text(double x) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

std::string Range::text() const {
  if (high == kInfinity) return (low_open ? "> " : ">= ") + number_text(low);
  if (low == -kInfinity) return (high_open ? "< " : "<= ") + number_text(high);
  return std::string("in ") + (low_open ? "(" : "[") + number_text(low) + ", " + number_text(high) +
         (high_open ? ")" : "]");
}

constexpr Range kAnyValue{-kInfinity, kInfinity, true, true};
constexpr Range kPositive{0.0, kInfinity, true, true};
constexpr Range kNonNegative{0.0, kInfinity, false, true};

std::string join(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& word : words) out += (out.empty() ? "" : ", ") + word;
  return out;
}

// A plain (unquoted) scalar, i.e. one YAML may resolve to a number or a bool.
bool is_plain_scalar(const YAML::Node& node) {
  return node.IsScalar() && node.Tag() != "!";
}

double parse_number(const YAML::Node& node, const std::string& key, const Origin& origin) {
  if (node.IsNull()) fail(key + ": missing value, expected a number", origin.at(node));
  if (!node.IsScalar()) fail(key + ": expected a number, got a list or mapping", origin.at(node));
  if (!is_plain_scalar(node))
    fail(key + ": expected a number, got a quoted string", origin.at(node));
  const std::string& text = node.Scalar();
  static const std::vector<std::string> yaml_infinities = {
      ".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF", "-.inf", "-.Inf", "-.INF"};
  static const std::vector<std::string> yaml_nans = {".nan", ".NaN", ".NAN"};
  double value = 0.0;
  if (std::find(yaml_infinities.begin(), yaml_infinities.end(), text) != yaml_infinities.end()) {
    value = kInfinity;
  } else if (std::find(yaml_nans.begin(), yaml_nans.end(), text) != yaml_nans.end()) {
    value = std::numeric_limits<double>::quiet_NaN();
  } else {
    // from_chars rejects a leading '+', which YAML allows; skip it.
    const char* first = text.data() + (text.size() > 1 && text[0] == '+' ? 1 : 0);
    const char* last = text.data() + text.size();
    const auto result = std::from_chars(first, last, value);
    if (text.empty() || result.ec != std::errc() || result.ptr != last)
      fail(key + ": expected a number, got '" + text + "'", origin.at(node));
  }
  if (!std::isfinite(value)) fail(key + ": value must be finite", origin.at(node));
  return value;
}

void check_range(double value, const Range& range, const char* unit, const std::string& key,
                 const SourceLocation& where) {
  if (!range.contains(value))
    fail(key + " must be " + range.text() + " " + unit + ", got " + number_text(value), where);
}

// One configuration key: how to set it from a YAML node and how to print it.
struct Entry {
  std::string key;                                                     // dotted name
  bool is_list = false;                                                // a flow sequence
  std::function<void(Config&, const YAML::Node&, const Origin&)> set;  // parse, check, store
  std::function<std::string(const Config&)> text;                      // YAML text; "null" if unset
};

// `field` is a generic lambda returning a reference to the member, for const and non-const Config.
template <class Field>
Entry number_entry(std::string key, Field field, Range range, const char* unit) {
  Entry entry;
  entry.key = key;
  entry.set = [key, field, range, unit](Config& config, const YAML::Node& node,
                                        const Origin& origin) {
    const double value = parse_number(node, key, origin);
    check_range(value, range, unit, key, origin.at(node));
    field(config) = value;
  };
  entry.text = [field](const Config& config) { return number_text(field(config)); };
  return entry;
}

template <class Field>
Entry list_entry(std::string key, Field field, Range range, const char* unit) {
  Entry entry;
  entry.key = key;
  entry.is_list = true;
  entry.set = [key, field, range, unit](Config& config, const YAML::Node& node,
                                        const Origin& origin) {
    if (!node.IsSequence())
      fail(key + ": expected a list of 3 numbers " + unit + ", e.g. [0, 0, 0]", origin.at(node));
    if (node.size() != 3)
      fail(key + ": expected a list of 3 numbers " + unit + ", got " + std::to_string(node.size()) +
               " entries",
           origin.at(node));
    std::array<double, 3> values{};
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string element_key = key + "[" + std::to_string(i) + "]";
      values[i] = parse_number(node[i], element_key, origin);
      check_range(values[i], range, unit, element_key, origin.at(node[i]));
    }
    field(config) = values;
  };
  entry.text = [field](const Config& config) {
    const std::array<double, 3>& values = field(config);
    return "[" + number_text(values[0]) + ", " + number_text(values[1]) + ", " +
           number_text(values[2]) + "]";
  };
  return entry;
}

template <class Field>
Entry bool_entry(std::string key, Field field) {
  Entry entry;
  entry.key = key;
  entry.set = [key, field](Config& config, const YAML::Node& node, const Origin& origin) {
    static const std::vector<std::string> trues = {"true", "True", "TRUE"};
    static const std::vector<std::string> falses = {"false", "False", "FALSE"};
    const std::string text = node.IsScalar() ? node.Scalar() : std::string();
    if (is_plain_scalar(node) && std::find(trues.begin(), trues.end(), text) != trues.end()) {
      field(config) = true;
    } else if (is_plain_scalar(node) &&
               std::find(falses.begin(), falses.end(), text) != falses.end()) {
      field(config) = false;
    } else {
      fail(key + ": expected true or false", origin.at(node));
    }
  };
  entry.text = [field](const Config& config) { return field(config) ? "true" : "false"; };
  return entry;
}

template <class Enum, class Field>
Entry enum_entry(std::string key, Field field, std::vector<std::pair<std::string, Enum>> names) {
  Entry entry;
  entry.key = key;
  entry.set = [key, field, names](Config& config, const YAML::Node& node, const Origin& origin) {
    std::vector<std::string> allowed;
    for (const auto& [name, value] : names) {
      if (node.IsScalar() && node.Scalar() == name) {
        field(config) = value;
        return;
      }
      allowed.push_back(name);
    }
    const std::string got = node.IsScalar() ? "'" + node.Scalar() + "'" : "a list or mapping";
    fail(key + ": bad value " + got + "; allowed values: " + join(allowed), origin.at(node));
  };
  entry.text = [field, names](const Config& config) {
    for (const auto& [name, value] : names)
      if (field(config) == value) return name;
    return std::string("null");
  };
  return entry;
}

// A bound that may be unset, stored as the infinite `unbounded` value meaning "no bound" (the
// library's own default); `null` (from apply_setting or --set) unsets it.
template <class Field>
Entry bound_entry(std::string key, Field field, Range range, const char* unit, double unbounded) {
  Entry entry;
  entry.key = key;
  entry.set = [key, field, range, unit, unbounded](Config& config, const YAML::Node& node,
                                                   const Origin& origin) {
    if (node.IsNull()) {
      field(config) = unbounded;
      return;
    }
    const double value = parse_number(node, key, origin);
    check_range(value, range, unit, key, origin.at(node));
    field(config) = value;
  };
  entry.text = [field, unbounded](const Config& config) {
    return field(config) == unbounded ? std::string("null") : number_text(field(config));
  };
  return entry;
}

// A MotionSettings value is checked by motion_check(), the rule the stepper applies, on the
// defaults with this one value in place, so that each key is judged alone.
void check_motion_value(double MotionSettings::*member, double value, const std::string& key,
                        const SourceLocation& where) {
  MotionSettings motion;
  motion.*member = value;
  const TickStatus status = motion_check(motion);
  if (status != TickStatus::working)
    fail(key + ": " + describe(status) + ", got " + number_text(value), where);
}

// planner.servo_period and planner.acceleration.
Entry motion_entry(std::string key, double MotionSettings::*member) {
  Entry entry;
  entry.key = key;
  entry.set = [key, member](Config& config, const YAML::Node& node, const Origin& origin) {
    const double value = parse_number(node, key, origin);
    check_motion_value(member, value, key, origin.at(node));
    config.planner.motion.*member = value;
  };
  entry.text = [member](const Config& config) {
    return number_text(config.planner.motion.*member);
  };
  return entry;
}

// planner.speed: set, it replaces the F of extrusion moves; unset (`null`), point lists and demos
// run at the default MotionSettings speed.
Entry planner_speed_entry() {
  Entry entry;
  entry.key = "planner.speed";
  entry.set = [key = entry.key](Config& config, const YAML::Node& node, const Origin& origin) {
    ProgramSettings& planner = config.planner;
    if (node.IsNull()) {
      planner.motion.speed = MotionSettings{}.speed;
      planner.speed_overrides_feed = false;
      return;
    }
    const double value = parse_number(node, key, origin);
    check_motion_value(&MotionSettings::speed, value, key, origin.at(node));
    planner.motion.speed = value;
    planner.speed_overrides_feed = true;
  };
  entry.text = [](const Config& config) {
    const ProgramSettings& planner = config.planner;
    return planner.speed_overrides_feed ? number_text(planner.motion.speed) : std::string("null");
  };
  return entry;
}

// planner.blend.delta and planner.blend.tolerance: the one given sets BlendSettings::sizing, so
// that setting one clears the other; the other prints as `null`.
Entry blend_size_entry(std::string key, BlendSizing sizing) {
  Entry entry;
  entry.key = key;
  entry.set = [key, sizing](Config& config, const YAML::Node& node, const Origin& origin) {
    const double value = parse_number(node, key, origin);
    check_range(value, kPositive, "[mm]", key, origin.at(node));
    config.planner.path.blend.size = value;
    config.planner.path.blend.sizing = sizing;
  };
  entry.text = [sizing](const Config& config) {
    const BlendSettings& blend = config.planner.path.blend;
    return blend.sizing == sizing ? number_text(blend.size) : std::string("null");
  };
  return entry;
}

// planner.window_vertices: a whole count, 0 (every run whole) or at least 16, as a window needs
// room for the overlap it hands over in.
Entry window_entry() {
  Entry entry;
  entry.key = "planner.window_vertices";
  entry.set = [](Config& config, const YAML::Node& node, const Origin& origin) {
    const double value = parse_number(node, "planner.window_vertices", origin);
    if (!(value == std::floor(value) && (value == 0 || (value >= 16 && value <= 1e8))))
      fail("planner.window_vertices must be 0 or a whole number in [16, 1e8] [count], got " +
               number_text(value),
           origin.at(node));
    config.planner.window_vertices = static_cast<std::size_t>(value);
  };
  entry.text = [](const Config& config) {
    return number_text(static_cast<double>(config.planner.window_vertices));
  };
  return entry;
}

// A number that may be unset; `null` (from apply_setting or --set) unsets it.
template <class Field>
Entry optional_number_entry(std::string key, Field field, Range range, const char* unit) {
  Entry entry;
  entry.key = key;
  entry.set = [key, field, range, unit](Config& config, const YAML::Node& node,
                                        const Origin& origin) {
    if (node.IsNull()) {
      field(config).reset();
      return;
    }
    const double value = parse_number(node, key, origin);
    check_range(value, range, unit, key, origin.at(node));
    field(config) = value;
  };
  entry.text = [field](const Config& config) {
    return field(config) ? number_text(*field(config)) : std::string("null");
  };
  return entry;
}

// A list of 3 numbers that may be unset; `null` unsets it.
template <class Field>
Entry optional_list_entry(std::string key, Field field, Range range, const char* unit) {
  Entry entry = list_entry(
      key, [](auto& c) -> auto& { return c.machine.delta.tower_angle; }, range, unit);
  const auto set_list = entry.set;
  entry.set = [field, set_list](Config& config, const YAML::Node& node, const Origin& origin) {
    if (node.IsNull()) {
      field(config).reset();
      return;
    }
    // Parse through the plain list entry on a scratch copy, then move the values over.
    Config scratch = config;
    set_list(scratch, node, origin);
    field(config) = scratch.machine.delta.tower_angle;
  };
  entry.text = [field](const Config& config) {
    if (!field(config)) return std::string("null");
    const std::array<double, 3>& values = *field(config);
    return "[" + number_text(values[0]) + ", " + number_text(values[1]) + ", " +
           number_text(values[2]) + "]";
  };
  return entry;
}

// The machine.* keys: kinematics, delta geometry, limits and the travel the firmware allows.
void add_machine_entries(std::vector<Entry>& t) {
  t.push_back(enum_entry<Kinematics>(
      "machine.kinematics", [](auto& c) -> auto& { return c.machine.kinematics; },
      {{"delta", Kinematics::delta}, {"cartesian", Kinematics::cartesian}}));
  t.push_back(number_entry(
      "machine.delta_radius", [](auto& c) -> auto& { return c.machine.delta.delta_radius; },
      kPositive, "[mm]"));
  t.push_back(number_entry(
      "machine.arm_length", [](auto& c) -> auto& { return c.machine.delta.arm_length; }, kPositive,
      "[mm]"));
  t.push_back(list_entry(
      "machine.tower_angles", [](auto& c) -> auto& { return c.machine.delta.tower_angle; },
      kAnyValue, "[deg]"));
  t.push_back(list_entry(
      "machine.tower_radius_trim", [](auto& c) -> auto& { return c.machine.delta.radius_trim; },
      kAnyValue, "[mm]"));
  t.push_back(list_entry(
      "machine.tower_angle_trim", [](auto& c) -> auto& { return c.machine.delta.angle_trim; },
      kAnyValue, "[deg]"));
  t.push_back(list_entry(
      "machine.arm_length_trim", [](auto& c) -> auto& { return c.machine.delta.arm_length_trim; },
      kAnyValue, "[mm]"));
  t.push_back(list_entry(
      "machine.carriage_offsets", [](auto& c) -> auto& { return c.machine.delta.carriage_offset; },
      kAnyValue, "[mm]"));
  t.push_back(number_entry(
      "machine.carriage_min", [](auto& c) -> auto& { return c.machine.delta.carriage_min; },
      kAnyValue, "[mm]"));
  t.push_back(number_entry(
      "machine.carriage_max", [](auto& c) -> auto& { return c.machine.delta.carriage_max; },
      kAnyValue, "[mm]"));
  t.push_back(number_entry(
      "machine.min_arm_angle", [](auto& c) -> auto& { return c.machine.delta.min_arm_angle; },
      Range{0.0, 90.0, false, true}, "[deg]"));
  t.push_back(number_entry(
      "machine.max_joint_velocity",
      [](auto& c) -> auto& { return c.machine.limits.max_joint_velocity; }, kPositive, "[mm/s]"));
  t.push_back(number_entry(
      "machine.max_joint_acceleration",
      [](auto& c) -> auto& { return c.machine.limits.max_joint_acceleration; }, kPositive,
      "[mm/s^2]"));
  t.push_back(number_entry(
      "machine.max_acceleration",
      [](auto& c) -> auto& { return c.machine.limits.max_acceleration; }, kPositive, "[mm/s^2]"));
  t.push_back(number_entry(
      "machine.max_speed", [](auto& c) -> auto& { return c.machine.limits.max_speed; }, kPositive,
      "[mm/s]"));
  t.push_back(bound_entry(
      "machine.print_radius", [](auto& c) -> auto& { return c.machine.delta.print_radius; },
      kPositive, "[mm]", kInfinity));
  t.push_back(bound_entry(
      "machine.minimum_z_position", [](auto& c) -> auto& { return c.machine.delta.min_z; },
      kAnyValue, "[mm]", -kInfinity));
  t.push_back(optional_list_entry(
      "machine.position_endstop", [](auto& c) -> auto& { return c.machine.position_endstop; },
      kAnyValue, "[mm]"));
  t.push_back(optional_list_entry(
      "machine.home_position", [](auto& c) -> auto& { return c.machine.home_position; }, kAnyValue,
      "[mm]"));
  t.push_back(optional_list_entry(
      "machine.position_min", [](auto& c) -> auto& { return c.machine.position_min; }, kAnyValue,
      "[mm]"));
  t.push_back(optional_list_entry(
      "machine.position_max", [](auto& c) -> auto& { return c.machine.position_max; }, kAnyValue,
      "[mm]"));
}

// The planner.* keys: motion, feeds, speed policy, path building and blends.
void add_planner_entries(std::vector<Entry>& t) {
  t.push_back(motion_entry("planner.servo_period", &MotionSettings::servo_period));
  t.push_back(planner_speed_entry());
  t.push_back(motion_entry("planner.acceleration", &MotionSettings::acceleration));
  t.push_back(optional_number_entry(
      "planner.max_jerk", [](auto& c) -> auto& { return c.planner.max_jerk; }, kPositive,
      "[mm/s^3]"));
  t.push_back(window_entry());
  t.push_back(number_entry(
      "planner.travel_speed", [](auto& c) -> auto& { return c.planner.travel_speed; }, kPositive,
      "[mm/s]"));
  t.push_back(
      enum_entry<StepperMode>("planner.stepper", [](auto& c) -> auto& { return c.planner.stepper; },
                              {{"taylor", StepperMode::taylor}, {"exact", StepperMode::exact}}));
  t.push_back(enum_entry<SpeedPolicy>("planner.speed_policy",
                                      [](auto& c) -> auto& { return c.planner.speed_policy; },
                                      {{"profile", SpeedPolicy::profile},
                                       {"fixed", SpeedPolicy::fixed},
                                       {"max_feasible", SpeedPolicy::max_feasible}}));
  t.push_back(number_entry(
      "planner.min_corner_speed", [](auto& c) -> auto& { return c.planner.min_corner_speed; },
      kNonNegative, "[mm/s]"));
  t.push_back(number_entry(
      "planner.reversal_angle", [](auto& c) -> auto& { return c.planner.path.reversal_angle_deg; },
      Range{0.0, 180.0, true, false}, "[deg]"));
  t.push_back(number_entry(
      "planner.collinear_angle",
      [](auto& c) -> auto& { return c.planner.path.collinear_angle_deg; },
      Range{0.0, 180.0, false, true}, "[deg]"));
  t.push_back(number_entry(
      "planner.merge_distance", [](auto& c) -> auto& { return c.planner.path.merge_distance; },
      kNonNegative, "[mm]"));
  t.push_back(enum_entry<BlendShape>("planner.blend.shape",
                                     [](auto& c) -> auto& { return c.planner.path.blend.shape; },
                                     {{"parabola", BlendShape::parabola},
                                      {"rational", BlendShape::rational},
                                      {"circular", BlendShape::circular},
                                      {"g2", BlendShape::g2}}));
  t.push_back(blend_size_entry("planner.blend.delta", BlendSizing::delta));
  t.push_back(blend_size_entry("planner.blend.tolerance", BlendSizing::tolerance));
  t.push_back(number_entry(
      "planner.blend.weight", [](auto& c) -> auto& { return c.planner.path.blend.weight; },
      Range{0.0, max_blend_weight, false, false}, "[-]"));
}

// The gcode.* and output.* keys.
void add_input_output_entries(std::vector<Entry>& t) {
  t.push_back(number_entry(
      "gcode.arc_tolerance", [](auto& c) -> auto& { return c.gcode.arc_chord_tolerance; },
      kPositive, "[mm]"));
  t.push_back(bool_entry(
      "gcode.skip_malformed", [](auto& c) -> auto& { return c.gcode.skip_malformed; }));
  t.push_back(enum_entry<M204Dialect>(
      "gcode.m204", [](auto& c) -> auto& { return c.gcode.m204; },
      {{"marlin", M204Dialect::marlin}, {"klipper", M204Dialect::klipper}}));
  t.push_back(enum_entry<OutputFormat>("output.format",
                                       [](auto& c) -> auto& { return c.output.format; },
                                       {{"csv", OutputFormat::csv}, {"bin", OutputFormat::bin}}));
  t.push_back(bool_entry(
      "output.direct_io", [](auto& c) -> auto& { return c.output.direct_io; }));
}

// Every key, in the order of config/default.yaml.
const std::vector<Entry>& entries() {
  static const std::vector<Entry> table = [] {
    std::vector<Entry> t;
    add_machine_entries(t);
    add_planner_entries(t);
    add_input_output_entries(t);
    return t;
  }();
  return table;
}

const Entry* find_entry(const std::string& key) {
  for (const Entry& entry : entries())
    if (entry.key == key) return &entry;
  return nullptr;
}

// True if `name` is a proper dotted prefix of some key ("planner", "planner.blend").
bool is_section(const std::string& name) {
  for (const Entry& entry : entries())
    if (entry.key.size() > name.size() && entry.key.compare(0, name.size(), name) == 0 &&
        entry.key[name.size()] == '.')
      return true;
  return false;
}

// The names directly inside `section` ("" is the top level, where all are sections), subsections
// marked below the top level, in table order.
std::vector<std::string> children(const std::string& section) {
  const std::string prefix = section.empty() ? "" : section + ".";
  std::vector<std::string> names;
  for (const Entry& entry : entries()) {
    if (entry.key.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = entry.key.substr(prefix.size());
    const std::size_t dot = rest.find('.');
    const std::string name = dot == std::string::npos ? rest
                             : section.empty()        ? rest.substr(0, dot)
                                                      : rest.substr(0, dot) + " (section)";
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  return names;
}

// Where to point for a conflict between `keys`: the one of them that came last.
using Locate = std::function<SourceLocation(const std::vector<std::string>& keys)>;

// The keys that fill LinearDeltaGeometry, for pointing at a geometry problem: the one given last
// (latest line, latest source); on a tie the later in this list, so the arms and radius that
// most problems are about come last.
const std::vector<std::string>& delta_geometry_keys() {
  static const std::vector<std::string> keys = {
      "machine.carriage_offsets", "machine.print_radius",      "machine.minimum_z_position",
      "machine.carriage_min",     "machine.carriage_max",      "machine.tower_angles",
      "machine.tower_angle_trim", "machine.tower_radius_trim", "machine.arm_length_trim",
      "machine.min_arm_angle",    "machine.delta_radius",      "machine.arm_length"};
  return keys;
}

// The library's own check of a geometry (one rule for the configuration and for code that
// builds a LinearDelta), its message prefixed with where the values come from.
void check_geometry(const LinearDeltaGeometry& geometry, const std::string& context,
                    const SourceLocation& where) {
  char message[320];
  if (geometry_problem(geometry, message, sizeof message)) fail(context + message, where);
}

// No carriage above carriage_max at its endstop, or G28 would ask for it. Needs a valid geometry.
void check_endstop_carriages(const MachineConfig& machine, const Locate& locate) {
  static const char* const towers[] = {"A", "B", "C"};
  const Eigen::Vector3d q = endstop_carriage_heights(machine);
  for (int i = 0; i < 3; ++i)
    if (!(q(i) <= machine.delta.carriage_max))
      fail("tower " + std::string(towers[i]) + ": the carriage at machine.position_endstop (" +
               number_text(q(i)) + " mm) is above machine.carriage_max (" +
               number_text(machine.delta.carriage_max) + " mm)",
           locate({"machine.carriage_max", "machine.position_endstop"}));
}

// A delta's geometry as given, then the endstops, then the geometry with the bounds the
// endstops and the home add (delta_geometry() needs the first two to hold).
void check_delta(const MachineConfig& machine, const Locate& locate) {
  check_geometry(machine.delta, "machine: ", locate(delta_geometry_keys()));
  if (!machine.position_endstop && !machine.home_position) return;
  if (machine.position_endstop) check_endstop_carriages(machine, locate);
  std::vector<std::string> keys = delta_geometry_keys();
  keys.insert(keys.end(), {"machine.position_endstop", "machine.home_position"});
  check_geometry(
      delta_geometry(machine),
      "machine.position_endstop / machine.home_position with this geometry: ", locate(keys));
}

// Cross-key checks; `locate(keys)` says where to point.
void check_consistency(const Config& config, const Locate& locate) {
  if (config.machine.kinematics == Kinematics::delta) check_delta(config.machine, locate);
  const PathSettings& path = config.planner.path;
  if (!angles_valid(path))
    fail("planner.collinear_angle must be below planner.reversal_angle",
         locate({"planner.reversal_angle", "planner.collinear_angle"}));
}

// Reads one mapping of the YAML tree into `config`, recursing into sections.
class Loader {
 public:
  Loader(Config& config, Origin origin) : config_(config), origin_(std::move(origin)) {}

  void read_document(const YAML::Node& root) {
    if (root.IsNull()) return;
    if (!root.IsMap())
      fail("expected a mapping of sections (" + join(children("")) + ")", origin_.at(root));
    read_map(root, "");
    if (seen_.count("planner.blend.delta") != 0 && seen_.count("planner.blend.tolerance") != 0)
      fail("planner.blend.delta and planner.blend.tolerance exclude each other; give one",
           locate("planner.blend.tolerance"));
  }

  // Every key (and section) given, with where.
  const std::map<std::string, SourceLocation>& seen() const { return seen_; }

  // Where `key` was given, or the file alone if it was not.
  SourceLocation locate(const std::string& key) const { return locate(std::vector{key}); }

  // The latest line of the given `keys`, or the file alone if none was given.
  SourceLocation locate(const std::vector<std::string>& keys) const {
    SourceLocation where{origin_.file, 0, 0, ""};
    for (const std::string& key : keys) {
      const auto found = seen_.find(key);
      if (found != seen_.end() && found->second.line >= where.line) where = found->second;
    }
    return where;
  }

 private:
  void read_map(const YAML::Node& map, const std::string& section) {
    for (const auto& pair : map) {
      const YAML::Node& key_node = pair.first;
      const YAML::Node& value = pair.second;
      if (!key_node.IsScalar())
        fail("keys must be plain names" + in_section(section), origin_.at(key_node));
      const std::string name = key_node.Scalar();
      const std::string full = section.empty() ? name : section + "." + name;
      const Entry* entry = find_entry(full);
      const bool section_name = entry == nullptr && is_section(full);
      if (entry == nullptr && !section_name) {
        const std::string what = section.empty() ? "unknown section '" : "unknown key '";
        const std::string valid = section.empty() ? "; valid sections: " : "; valid keys there: ";
        fail(what + name + "'" + in_section(section) + valid + join(children(section)),
             origin_.at(key_node));
      }
      const auto previous = seen_.find(full);
      if (previous != seen_.end())
        fail("duplicate key '" + full + "' (first given at line " +
                 std::to_string(previous->second.line) + ")",
             origin_.at(key_node));
      seen_[full] = origin_.at(section_name ? key_node : value);
      if (entry != nullptr && value.IsNull()) {
        // An empty value has no useful mark of its own (yaml-cpp puts it at the next token).
        fail(full + ": missing value", origin_.at(key_node));
      } else if (entry != nullptr) {
        entry->set(config_, value, origin_);
      } else if (value.IsMap()) {
        read_map(value, full);
      } else if (!value.IsNull()) {
        fail("'" + full + "' is a section: expected a mapping of " + join(children(full)),
             origin_.at(value));
      }
    }
  }

  static std::string in_section(const std::string& section) {
    return section.empty() ? "" : " in section '" + section + "'";
  }

  Config& config_;
  Origin origin_;
  std::map<std::string, SourceLocation> seen_;
};

std::string trim(const std::string& text) {
  const std::size_t first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return {};
  const std::size_t last = text.find_last_not_of(" \t");
  return text.substr(first, last - first + 1);
}

}  // namespace

namespace {

Config load_yaml(const std::string& yaml, const std::string& display_name, ConfigSources* sources) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    SourceLocation where{display_name, 0, 0, ""};
    if (e.mark.line >= 0) where.line = static_cast<std::size_t>(e.mark.line) + 1;
    if (e.mark.column >= 0) where.column = static_cast<std::size_t>(e.mark.column) + 1;
    fail("YAML syntax error: " + e.msg, where);
  }
  Config config = default_config();
  Loader loader(config, Origin{display_name, "", std::nullopt});
  loader.read_document(root);
  check_consistency(
      config, [&loader](const std::vector<std::string>& keys) { return loader.locate(keys); });
  if (sources != nullptr) {
    for (const auto& [key, where] : loader.seen())
      if (find_entry(key) != nullptr)
        (*sources)[key] = display_name + ":" + std::to_string(where.line);
  }
  return config;
}

std::string read_config_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot open configuration file", SourceLocation{path, 0, 0, ""});
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail("read error", SourceLocation{path, 0, 0, ""});
  return text.str();
}

}  // namespace

Config load_config_string(const std::string& yaml, const std::string& display_name) {
  return load_yaml(yaml, display_name, nullptr);
}

Config load_config_file(const std::string& path) {
  return load_yaml(read_config_text(path), path, nullptr);
}

Config load_config_file(const std::string& path, ConfigSources& sources) {
  return load_yaml(read_config_text(path), path, &sources);
}

ConfigSources default_sources() {
  ConfigSources sources;
  for (const Entry& entry : entries()) sources[entry.key] = "default";
  return sources;
}

void apply_override(Config& config, const std::string& assignment, ConfigSources& sources) {
  apply_override(config, assignment);
  const std::size_t equals = assignment.find('=');
  sources[trim(assignment.substr(0, equals))] = "--set " + assignment;
}

void apply_setting(Config& config, const std::string& key, const std::string& value,
                   const SourceLocation& where, const std::string& source, ConfigSources& sources) {
  const Entry* entry = find_entry(key);
  if (entry == nullptr) fail("internal: '" + key + "' is not a key", where);
  YAML::Node node;
  try {
    node = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    fail(key + ": value '" + value + "' is not valid YAML: " + e.msg, where);
  }
  Origin origin{where.file, "", where};
  Config updated = config;
  entry->set(updated, node, origin);
  config = updated;
  sources[key] = source;
}

void apply_override(Config& config, const std::string& assignment) {
  const SourceLocation where{"", 0, 0, "--set " + assignment};
  const std::size_t equals = assignment.find('=');
  if (equals == std::string::npos) fail("expected KEY=VALUE", where);
  const std::string key = trim(assignment.substr(0, equals));
  std::string value = trim(assignment.substr(equals + 1));
  const Entry* entry = find_entry(key);
  if (entry == nullptr) {
    // List the keys of the deepest known section the key starts in, or all keys.
    std::string section = key;
    while (!section.empty() && !is_section(section)) {
      const std::size_t dot = section.rfind('.');
      section = dot == std::string::npos ? "" : section.substr(0, dot);
    }
    std::vector<std::string> valid;
    for (const std::string& candidate : config_keys())
      if (section.empty() || candidate.compare(0, section.size() + 1, section + ".") == 0)
        valid.push_back(candidate);
    const std::string what = section == key ? "' is a section, not a key" : "' is not a key";
    fail("'" + key + what + "; valid keys" + (section.empty() ? "" : " in '" + section + "'") +
             ": " + join(valid),
         where);
  }
  if (value.empty()) fail(key + ": missing value", where);
  if (entry->is_list && value.front() != '[' && value != "null") value = "[" + value + "]";
  YAML::Node node;
  try {
    node = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    fail(key + ": value is not valid YAML: " + e.msg, where);
  }
  Config updated = config;
  entry->set(updated, node, Origin{"", assignment, std::nullopt});
  config = updated;
}

namespace {

// Re-checks every value through its parser, so that hand-built structs get the same checks.
void recheck_values(const Config& config) {
  Config scratch = config;
  for (const Entry& entry : entries()) {
    const std::string text = entry.text(config);
    if (text == "null") continue;
    entry.set(scratch, YAML::Load(text), Origin{"", entry.key + "=" + text, std::nullopt});
  }
}

}  // namespace

namespace {

// A source as ConfigSources records it: its rank in the order build_config() applies them (a
// later rank overrides) and, for a file, the file and line ("printer.cfg:67 [printer] ...",
// "A: printer.cfg:12 ..." for a tower list: tower A's line).
struct ParsedSource {
  int rank = 0;  // 0 default, 1 a file or derived, 2 demo:NAME, 3 --set or --format
  SourceLocation where;
};

ParsedSource parse_source(const std::string& source) {
  if (source == "default") return {};
  const SourceLocation text_only{"", 0, 0, "from " + source};
  if (source.rfind("--", 0) == 0) return {3, text_only};
  if (source.rfind("demo:", 0) == 0) return {2, text_only};
  const std::size_t start = source.size() > 3 && source[1] == ':' && source[2] == ' ' ? 3 : 0;
  for (std::size_t colon = source.find(':', start); colon != std::string::npos;
       colon = source.find(':', colon + 1)) {
    std::size_t end = colon + 1;
    while (end < source.size() && std::isdigit(static_cast<unsigned char>(source[end]))) ++end;
    if (end > colon + 1 && (end == source.size() || source[end] == ' ')) {
      const std::size_t line = std::stoul(source.substr(colon + 1, end - colon - 1));
      return {1, SourceLocation{source.substr(start, colon - start), line, 0, "from " + source}};
    }
  }
  return {1, text_only};
}

}  // namespace

void validate_config(const Config& config) {
  recheck_values(config);
  check_consistency(config, [](const std::vector<std::string>&) { return SourceLocation{}; });
}

void validate_config(const Config& config, const ConfigSources& sources) {
  recheck_values(config);
  // A settings conflict points at the key that came last, with its file and line when it came
  // from a file (e.g. a printer.cfg line); on a tie the later key of the list, the one the
  // message is about.
  check_consistency(config, [&sources](const std::vector<std::string>& keys) {
    ParsedSource last;
    for (const std::string& key : keys) {
      const auto found = sources.find(key);
      if (found == sources.end()) continue;
      const ParsedSource p = parse_source(found->second);
      const bool same_file = p.rank == 1 && last.rank == 1 && p.where.file == last.where.file;
      if (p.rank > last.rank ||
          (p.rank == last.rank && (!same_file || p.where.line >= last.where.line)))
        last = p;
    }
    return last.where;
  });
}

std::vector<std::string> config_keys() {
  std::vector<std::string> keys;
  for (const Entry& entry : entries()) keys.push_back(entry.key);
  return keys;
}

std::vector<std::pair<std::string, std::string>> flatten(const Config& config) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const Entry& entry : entries()) out.emplace_back(entry.key, entry.text(config));
  return out;
}

std::string to_yaml(const Config& config) {
  return to_yaml(config, ConfigSources{});
}

std::string to_yaml(const Config& config, const ConfigSources& sources) {
  std::string out = "# steadyfeed effective configuration\n";
  std::vector<std::string> open;  // sections of the previous key
  for (const auto& [key, text] : flatten(config)) {
    if (text == "null") continue;
    std::vector<std::string> parts;
    std::size_t begin = 0;
    for (std::size_t dot = key.find('.'); dot != std::string::npos; dot = key.find('.', begin)) {
      parts.push_back(key.substr(begin, dot - begin));
      begin = dot + 1;
    }
    std::size_t common = 0;
    while (common < open.size() && common < parts.size() && open[common] == parts[common]) ++common;
    for (std::size_t depth = common; depth < parts.size(); ++depth)
      out += std::string(2 * depth, ' ') + parts[depth] + ":\n";
    out += std::string(2 * parts.size(), ' ') + key.substr(begin) + ": " + text;
    const auto source = sources.find(key);
    if (source != sources.end() && source->second != "default") out += "  # from " + source->second;
    out += "\n";
    open = parts;
  }
  return out;
}

std::string find_default_config_near(const std::string& executable_path) {
  namespace fs = std::filesystem;
  if (executable_path.empty()) return {};
  std::error_code error;
  const fs::path exe = fs::absolute(fs::path(executable_path), error).lexically_normal();
  if (error) return {};
  auto is_file = [](const fs::path& path) {
    std::error_code ignored;
    return fs::is_regular_file(path, ignored);
  };
  fs::path dir = exe.parent_path();
  const fs::path local = dir / "config" / "default.yaml";
  if (is_file(local)) return local.string();
  const fs::path installed = dir.parent_path() / "share" / "steadyfeed" / "default.yaml";
  if (is_file(installed)) return installed.string();
  constexpr int kParentLevels = 6;
  for (int level = 0; level < kParentLevels && dir.has_relative_path(); ++level) {
    dir = dir.parent_path();
    const fs::path candidate = dir / "config" / "default.yaml";
    if (is_file(candidate)) return candidate.string();
  }
  return {};
}

std::string find_default_config(const std::string& argv0) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (!error) {
    const std::string found = find_default_config_near(self.string());
    if (!found.empty()) return found;
  }
  std::vector<fs::path> programs;
  if (argv0.find('/') != std::string::npos) {
    programs.emplace_back(argv0);
  } else if (!argv0.empty()) {
    const char* path_variable = std::getenv("PATH");
    std::istringstream dirs(path_variable != nullptr ? path_variable : "");
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
      const fs::path candidate = fs::path(dir.empty() ? "." : dir) / argv0;
      std::error_code ignored;
      if (fs::is_regular_file(candidate, ignored)) {
        programs.push_back(candidate);
        break;
      }
    }
  }
  for (const fs::path& program : programs) {
    std::string found = find_default_config_near(program.string());
    if (!found.empty()) return found;
    const fs::path resolved = fs::canonical(program, error);  // through symlinks
    if (!error) found = find_default_config_near(resolved.string());
    if (!found.empty()) return found;
  }
  return {};
}

}  // namespace steadyfeed
