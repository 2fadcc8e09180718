// Marlin delta settings -> machine settings. Letters as Marlin 2.1 reads them
// (Marlin/src/gcode/calibrate/M665.cpp, M666.cpp): M665 H L R S X Y Z A B C, M666 X Y Z.

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "steadyfeed/io/machine_import.hpp"

namespace steadyfeed {

namespace {

// Marlin's tower angles before trims, towers A (X), B (Y), C (Z) [deg].
constexpr double kMarlinAngles[3] = {210.0, 330.0, 90.0};

std::string number_text(double x) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

std::string list_text(const std::array<double, 3>& v) {
  return "[" + number_text(v[0]) + ", " + number_text(v[1]) + ", " + number_text(v[2]) + "]";
}

// One parameter of an M665 or M666 line.
struct Word {
  double value = 0;
  SourceLocation where;  // file, line, column, "M665 L"
};

// The last value of every letter of M665, M666 and M851, as Marlin keeps them.
struct MarlinState {
  std::map<char, Word> m665, m666, m851;
  SourceLocation first;  // the first M665/M666 line
};

[[noreturn]] void fail(const std::string& message, const SourceLocation& where) {
  throw Error(ErrorKind::config, message, where);
}

// The command part of a line: without M503's "echo:", a line number, a ';' comment or a
// checksum; empty for none.
std::string command_text(std::string line, std::size_t& column) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
  line = line.substr(0, line.find(';'));
  line = line.substr(0, line.find('*'));
  column = line.find_first_not_of(" \t");
  if (column == std::string::npos) return {};
  if (line.compare(column, 5, "echo:") == 0) {
    column = line.find_first_not_of(" \t", column + 5);
    if (column == std::string::npos) return {};
  }
  if (line[column] == 'N' || line[column] == 'n') {  // N123 line number
    std::size_t i = column + 1;
    while (i < line.size() && std::isdigit(static_cast<unsigned char>(line[i]))) ++i;
    column = line.find_first_not_of(" \t", i);
    if (column == std::string::npos) return {};
  }
  return line;
}

// "M665", "G1" ... in upper case: the letter and digits at `column`.
std::string command_word(const std::string& line, std::size_t column) {
  std::string word(1, static_cast<char>(std::toupper(static_cast<unsigned char>(line[column]))));
  std::size_t i = column + 1;
  while (i < line.size() && std::isdigit(static_cast<unsigned char>(line[i]))) word += line[i++];
  // G01 is G1 and G00 is G0: leading zeros go, but one digit stays.
  if (word.size() > 2 && word[1] == '0') {
    const std::size_t digit = std::min(word.find_first_not_of('0', 1), word.size() - 1);
    word.erase(1, digit - 1);
  }
  return word;
}

// Parses the letter words after the command into `words`.
void parse_words(const std::string& line, std::size_t column, const std::string& command,
                 const std::string& file, std::size_t number, std::map<char, Word>& words) {
  std::size_t i = column + command.size();
  while (i < line.size()) {
    if (line[i] == ' ' || line[i] == '\t') {
      ++i;
      continue;
    }
    const char letter = static_cast<char>(std::toupper(static_cast<unsigned char>(line[i])));
    const SourceLocation where{file, number, i + 1, command + " " + std::string(1, letter)};
    if (!std::isalpha(static_cast<unsigned char>(letter)))
      fail(command + ": expected a parameter letter", where);
    const std::size_t start = i + 1;
    std::size_t end = start;
    while (end < line.size() && line[end] != ' ' && line[end] != '\t') ++end;
    double value = 0;
    const char* first = line.data() + start + (start < end && line[start] == '+' ? 1 : 0);
    const auto result = std::from_chars(first, line.data() + end, value);
    if (start == end || result.ec != std::errc() || result.ptr != line.data() + end ||
        !std::isfinite(value))
      fail(where.text + ": expected a number, got '" + line.substr(start, end - start) + "'",
           where);
    words[letter] = Word{value, where};
    i = end;
  }
}

bool is_motion(const std::string& word) {
  return word == "G0" || word == "G1" || word == "G2" || word == "G3";
}

MarlinState read_state(std::istream& in, const std::string& name, bool stop_at_motion,
                       std::size_t* first_motion_line) {
  MarlinState state;
  std::string raw;
  std::size_t number = 0;
  if (first_motion_line != nullptr) *first_motion_line = 0;
  while (std::getline(in, raw)) {
    ++number;
    std::size_t column = 0;
    const std::string line = command_text(raw, column);
    if (line.empty()) continue;
    const std::string word = command_word(line, column);
    if (stop_at_motion && is_motion(word)) {
      if (first_motion_line != nullptr) *first_motion_line = number;
      break;
    }
    if (word != "M665" && word != "M666" && word != "M851") continue;
    if (state.first.line == 0 && word != "M851")
      state.first = SourceLocation{name, number, column + 1, word};
    parse_words(line, column, word, name, number,
                word == "M665"   ? state.m665
                : word == "M666" ? state.m666
                                 : state.m851);
  }
  return state;
}

std::string source_of(const Word& w) {
  return w.where.file + ":" + std::to_string(w.where.line) + " " + w.where.text;
}

// Three per-tower letters over the current values; sources joined.
std::array<double, 3> towers(const std::map<char, Word>& words, const char* letters,
                             std::array<double, 3> values, std::string& source) {
  for (int i = 0; i < 3; ++i) {
    const auto found = words.find(letters[i]);
    if (found == words.end()) continue;
    values[i] = found->second.value;
    source += (source.empty() ? "" : "; ") + source_of(found->second);
  }
  return values;
}

void add(MachineImport& out, const std::string& key, const std::string& value,
         const SourceLocation& where, const std::string& source) {
  out.settings.push_back(ImportedSetting{key, value, where, source});
}

// Without H, Marlin keeps the delta height it has (DELTA_HEIGHT of its build or EEPROM), which
// the file does not say: the home stays the configuration's, and a note says so.
void note_missing_height(const MarlinState& s, const MachineConfig& m, MachineImport& out) {
  const std::string home = m.position_endstop || m.home_position
                               ? "G28 keeps the configuration's machine.position_endstop / "
                                 "home_position"
                               : "G28 ends at (0, 0, 0) unless machine.position_endstop or "
                                 "home_position is set";
  out.notes.push_back(source_of(Word{0, s.first}) +
                      " without H: Marlin keeps its stored delta height, which this file does "
                      "not give; " +
                      home);
}

// The height G28 ends at [mm]: Marlin 2.1 homes a delta with a probe to z = H - M851 Z
// (motion.cpp, set_axis_is_at_home: delta_height less probe.offset.z).
double home_height(const MarlinState& s, const Word& h, std::string& source) {
  source = source_of(h);
  const auto probe = s.m851.find('Z');
  if (probe == s.m851.end()) return h.value;
  source += " less " + source_of(probe->second) + " (the probe's z offset)";
  return h.value - probe->second.value;
}

// H with M666: Klipper's position_endstop per tower is the home height less the adjustment (a
// negative adjustment leaves the carriage below its switch at home), G28 leaves the tool at
// (0, 0, height).
void add_height(const MarlinState& s, const MachineConfig& m, MachineImport& out) {
  const auto h = s.m665.find('H');
  if (h == s.m665.end()) {
    if (!s.m666.empty())
      fail("M666 needs the delta height: give M665 H as well", s.m666.begin()->second.where);
    note_missing_height(s, m, out);
    return;
  }
  std::string home_source;
  const double height = home_height(s, h->second, home_source);
  std::array<double, 3> adjust{0, 0, 0}, endstop{};
  std::string source = home_source;
  adjust = towers(s.m666, "XYZ", adjust, source);
  double top = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    endstop[i] = height - adjust[i];
    const double arm = m.delta.arm_length + m.delta.arm_length_trim[i];
    const double radius = m.delta.delta_radius + m.delta.radius_trim[i];
    top = std::max(top, endstop[i] + std::sqrt(std::fmax(arm * arm - radius * radius, 0.0)));
  }
  add(out, "machine.position_endstop", list_text(endstop), h->second.where,
      source + " (H minus the M666 adjustment)");
  add(out, "machine.home_position", list_text({0.0, 0.0, height}), h->second.where,
      home_source + " (Marlin's G28 ends at x = y = 0, z = H less the probe offset)");
  add(out, "machine.carriage_max", number_text(top), h->second.where,
      source + ": derived: the highest carriage at its endstop");
}

void check_letters(const MarlinState& s, MachineImport& out) {
  for (const auto& [letter, word] : s.m666)
    if (letter != 'X' && letter != 'Y' && letter != 'Z')
      fail("M666 " + std::string(1, letter) + " is not a delta endstop letter (X, Y, Z)",
           word.where);
    else if (word.value > 0)
      fail(word.where.text + ": Marlin's endstop adjustments must be <= 0 (M666 refuses them)",
           word.where);
  for (const auto& [letter, word] : s.m665) {
    if (letter == 'S')
      out.notes.push_back(source_of(word) +
                          ": segments per second is not used (the path is planned exactly)");
    else if (std::string("HLRXYZABC").find(letter) == std::string::npos)
      fail(word.where.text + " is not a Marlin 2.1 M665 letter (H L R S X Y Z A B C)", word.where);
  }
}

}  // namespace

MachineImport read_marlin_delta(std::istream& in, const std::string& name,
                                const MachineConfig& current, bool stop_at_motion,
                                std::size_t* first_motion_line) {
  const MarlinState s = read_state(in, name, stop_at_motion, first_motion_line);
  MachineImport out;
  out.format = "marlin";
  if (s.first.line == 0) return out;
  check_letters(s, out);
  MachineConfig m = current;  // with the new values, for the derived ones
  add(out, "machine.kinematics", "delta", s.first, source_of(Word{0, s.first}));
  for (const auto& [letter, key] :
       {std::pair<char, const char*>{'L', "machine.arm_length"}, {'R', "machine.delta_radius"}}) {
    const auto found = s.m665.find(letter);
    if (found == s.m665.end()) continue;
    (letter == 'L' ? m.delta.arm_length : m.delta.delta_radius) = found->second.value;
    add(out, key, number_text(found->second.value), found->second.where, source_of(found->second));
  }
  std::string source;
  m.delta.angle_trim = towers(s.m665, "XYZ", m.delta.angle_trim, source);
  if (!source.empty())
    add(out, "machine.tower_angle_trim", list_text(m.delta.angle_trim), s.first, source);
  source.clear();
  m.delta.arm_length_trim = towers(s.m665, "ABC", m.delta.arm_length_trim, source);
  if (!source.empty())
    add(out, "machine.arm_length_trim", list_text(m.delta.arm_length_trim), s.first, source);
  add(out, "machine.tower_angles",
      list_text({kMarlinAngles[0], kMarlinAngles[1], kMarlinAngles[2]}), s.first,
      "Marlin's tower angles, fixed at build time");
  add(out, "machine.carriage_offsets", "[0, 0, 0]", s.first,
      "Marlin's carriage positions are z + sqrt(L^2 - d^2), as ours with no offset");
  add_height(s, m, out);
  return out;
}

MachineImport read_machine_file(const std::string& path, const MachineConfig& current) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error(ErrorKind::config, "cannot open machine file", SourceLocation{path, 0, 0, ""});
  std::ostringstream text;
  text << in.rdbuf();
  // A Klipper file has section headers; its macros may hold M665 lines, so headers decide.
  std::istringstream lines(text.str());
  std::string raw;
  bool marlin = false;
  while (std::getline(lines, raw)) {
    if (!raw.empty() && raw[0] == '[') return read_klipper_config(path);
    std::size_t column = 0;
    const std::string line = command_text(raw, column);
    if (line.empty()) continue;
    const std::string word = command_word(line, column);
    marlin = marlin || word == "M665" || word == "M666";
  }
  if (!marlin) return read_klipper_config(path);
  std::istringstream again(text.str());
  return read_marlin_delta(again, path, current, false);
}

}  // namespace steadyfeed
