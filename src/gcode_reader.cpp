#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string_view>
#include <utility>

#include "gcode_arc.hpp"
#include "gcode_lexer.hpp"
#include "steadyfeed/io/gcode.hpp"
#include "steadyfeed/plan/error.hpp"

namespace steadyfeed {

using gcode::ArcGeometry;
using gcode::ArcPlane;
using gcode::LexedLine;
using gcode::WordState;

double Run::length() const {
  double total = 0.0;
  for (std::size_t k = 1; k < vertices.size(); ++k)
    total += (vertices[k].position - vertices[k - 1].position).norm();
  return total;
}

double Run::extrusion_per_mm() const {
  const double l = length();
  if (vertices.size() < 2 || l <= 0.0) return 0.0;
  return (vertices.back().e - vertices.front().e) / l;
}

namespace {

constexpr double mm_per_inch = 25.4;
constexpr double seconds_per_minute = 60.0;

enum class Motion { none, rapid, linear, clockwise, counter_clockwise, other };

// G codes that change modal state we do not model and that take no axis words; reported as
// events, but axis words on their line are still a move in the current motion mode.
bool is_passive_g(std::int32_t code10) {
  switch (code10) {
    case 400:
    case 410:
    case 420:
    case 430:
    case 490:
    case 540:
    case 550:
    case 560:
    case 570:
    case 580:
    case 590:
    case 591:
    case 592:
    case 593:
    case 610:
    case 611:
    case 640:
    case 800:
    case 930:
    case 940:
    case 950:
    case 980:
    case 990:
      return true;
    default:
      return false;
  }
}

// G codes of the RS274NGC motion group that we cannot plan (splines, threading, probing,
// canned cycles): later axis-only lines belong to them, not to the last G0..G3.
bool is_other_motion_g(std::int32_t code10) {
  if (code10 >= 810 && code10 <= 890) return true;
  if (code10 >= 381 && code10 <= 385) return true;
  switch (code10) {
    case 50:
    case 51:
    case 52:
    case 330:
    case 331:
    case 730:
    case 760:
      return true;
    default:
      return false;
  }
}

bool is_arc(Motion motion) {
  return motion == Motion::clockwise || motion == Motion::counter_clockwise;
}

// G0 to G3: the motion modes the reader turns into runs.
bool is_planned(Motion motion) {
  return motion != Motion::none && motion != Motion::other;
}

// The G and M codes whose effect the reader models on the line itself: motion mode, plane,
// units, distance modes and coordinate offsets. These, and only these, are not reported as
// events (G28 homes, but is reported too).
enum class ModelledCode {
  none,                 // any other command word
  motion,               // G0, G1, G2, G3
  plane_xy,             // G17
  plane_zx,             // G18
  plane_yz,             // G19
  inches,               // G20
  millimetres,          // G21
  absolute,             // G90
  relative,             // G91
  absolute_arc_centre,  // G90.1
  relative_arc_centre,  // G91.1
  machine_coordinates,  // G53
  set_position,         // G92
  clear_offsets,        // G92.1
  absolute_e,           // M82
  relative_e,           // M83
};

ModelledCode modelled_code(const gcode::CommandWord& c) {
  if (c.letter == 'M') {
    return c.code10 == 820   ? ModelledCode::absolute_e
           : c.code10 == 830 ? ModelledCode::relative_e
                             : ModelledCode::none;
  }
  if (c.letter != 'G') return ModelledCode::none;
  switch (c.code10) {
    case 0:
    case 10:
    case 20:
    case 30:
      return ModelledCode::motion;
    case 170:
      return ModelledCode::plane_xy;
    case 180:
      return ModelledCode::plane_zx;
    case 190:
      return ModelledCode::plane_yz;
    case 200:
      return ModelledCode::inches;
    case 210:
      return ModelledCode::millimetres;
    case 900:
      return ModelledCode::absolute;
    case 910:
      return ModelledCode::relative;
    case 901:
      return ModelledCode::absolute_arc_centre;
    case 911:
      return ModelledCode::relative_arc_centre;
    case 530:
      return ModelledCode::machine_coordinates;
    case 920:
      return ModelledCode::set_position;
    case 921:
      return ModelledCode::clear_offsets;
    default:
      return ModelledCode::none;
  }
}

std::string code_name(const gcode::CommandWord& word, std::string_view line) {
  if (word.letter == '@') return std::string(line.substr(word.column - 1, word.length));
  std::string name(1, word.letter);
  name += std::to_string(word.code10 / 10);
  if (word.code10 % 10 != 0) {
    name += '.';
    name += static_cast<char>('0' + word.code10 % 10);
  }
  return name;
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r'))
    text.remove_suffix(1);
  return text;
}

}  // namespace

class GcodeReader::Impl {
 public:
  explicit Impl(ParseOptions options) : options_(options) {}

  std::size_t chunk_size() const { return options_.chunk_size; }

  void begin(const std::string& file_name, RunSink& sink) {
    file_ = file_name;
    sink_ = &sink;
    carry_.clear();
    line_no_ = 0;
    position_.setZero();
    offset_.setZero();
    e_ = 0.0;
    e_offset_ = 0.0;
    modal_ = Modal{};
    modal_.feed = options_.default_feed;
    feed_warned_ = false;
    feed_factor_ = 1.0;
    flow_ = 1.0;
    flow_excess_ = 0.0;
    print_acceleration_ = travel_acceleration_ = retract_acceleration_ = 0.0;
    run_open_ = false;
    current_.vertices.clear();
    last_ = RunVertex{};
    summary_ = GcodeSummary{};
  }

  void feed(const char* data, std::size_t size) {
    const char* p = data;
    const char* end = data + size;
    while (p < end) {
      const void* found = std::memchr(p, '\n', static_cast<std::size_t>(end - p));
      if (found == nullptr) {
        carry_.append(p, static_cast<std::size_t>(end - p));
        return;
      }
      const char* nl = static_cast<const char*>(found);
      if (carry_.empty()) {
        process_line(std::string_view(p, static_cast<std::size_t>(nl - p)));
      } else {
        carry_.append(p, static_cast<std::size_t>(nl - p));
        process_line(carry_);
        carry_.clear();
      }
      p = nl + 1;
    }
  }

  GcodeSummary finish() {
    if (!carry_.empty()) {
      process_line(carry_);
      carry_.clear();
    }
    flush_run();
    summary_.final_e = e_ + flow_excess_;
    return std::move(summary_);
  }

  // The program's modal state: what a line leaves for the next. Kept once (modal_); a line works
  // on a copy that is committed only when the whole line is valid, so that a skipped line leaves
  // no trace.
  struct Modal {
    double unit = 1.0;  // [mm per program unit]
    bool absolute = true;
    bool relative_e = false;
    bool absolute_arc_centre = false;
    ArcPlane plane = gcode::plane_xy;
    Motion motion = Motion::none;
    gcode::CommandWord other_motion{};  // the unplannable motion command in effect
    double feed = 0.0;                  // [mm/s]
    bool feed_set = false;
  };

  // What the command words of one line ask for, before any of it is applied.
  struct LineCommands {
    Modal modal;                                      // the modal state after the line
    const gcode::CommandWord* motion_word = nullptr;  // its G0 to G3, if any
    bool consumer = false;             // a command that takes the axis words as its own parameters
    bool state_codes = false;          // a code that changes modal state we model or not
    bool set_position = false;         // G92
    bool clear_offsets = false;        // G92.1
    bool home = false;                 // G28
    bool machine_coordinates = false;  // G53
  };

  // What the line is.
  struct LineRole {
    bool axis_words = false;   // X, Y, Z, E, I, J, K or R present
    bool motion_line = false;  // the axis words are a move in the motion mode
    bool relevant = false;     // the line changes what the reader models
  };

  // Where a line sends the tool, in machine coordinates.
  struct MoveTarget {
    Eigen::Vector3d position;  // [mm]
    double e;                  // machine E [mm]
  };

  [[noreturn]] void fail(const std::string& message, std::size_t column, std::string_view text) {
    // Control bytes would vanish in a terminal; show them.
    std::string shown;
    for (const char c : text) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 && c != '\t') {
        static constexpr char hex[] = "0123456789abcdef";
        shown += "\\x";
        shown += hex[u >> 4];
        shown += hex[u & 15];
      } else {
        shown += c;
      }
    }
    throw Error(ErrorKind::input, message, SourceLocation{file_, line_no_, column, shown});
  }

  void warn(std::string message) {
    summary_.warnings.push_back(Warning{line_no_, std::move(message)});
    sink_->on_warning(summary_.warnings.back());
  }

  void event(const gcode::CommandWord& word, std::string_view line) {
    Event e{code_name(word, line), line_no_, std::string(line)};
    ++summary_.events_by_code[e.code];
    ++summary_.events;
    sink_->on_event(e);
  }

  void event(const char* code, std::string_view line) {
    Event e{code, line_no_, std::string(line)};
    ++summary_.events_by_code[e.code];
    ++summary_.events;
    sink_->on_event(e);
  }

  void process_line(std::string_view line) {
    ++line_no_;
    ++summary_.lines;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    std::size_t i = 0;
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i == line.size() || line[i] == ';') return;
    gcode::lex_line(line, lexed_);
    if (options_.skip_malformed) {
      try {
        execute(line);
      } catch (const Error& error) {
        ++summary_.skipped_lines;
        warn("skipped: " + error.message() +
             (error.where().text.empty() ? "" : " (near '" + error.where().text + "')"));
      }
    } else {
      execute(line);
    }
  }

  void execute(std::string_view line) {
    const LexedLine& w = lexed_;
    if (!w.checksum_ok) fail("checksum mismatch", w.checksum_column, trim(line));
    if (w.program_marker) return;
    if (w.unclosed_comment) warn("unclosed '(' comment runs to the end of the line");
    if (w.parameter_line) return event("#", line);
    if (w.o_word) return event("O", line);

    LineCommands commands = read_commands(line);
    const LineRole role = line_role(commands, line);
    read_feed(role, commands.modal, line);
    // Everything that can fail is checked before any state changes below.
    const MoveTarget target = move_target(commands, role.motion_line);
    const bool moves = check_move(commands, role.motion_line, target, line);

    modal_ = commands.modal;
    report_commands(role.motion_line, line);
    if (commands.clear_offsets) {
      offset_.setZero();
      e_offset_ = 0.0;
    }
    if (commands.set_position) apply_set_position();
    if (commands.home) apply_home();
    if (role.motion_line && modal_.motion == Motion::other) event(modal_.other_motion, line);
    if (moves) emit_line_move(target);
  }

  // The modal state after the line's command words, and what else they ask for; a copy, not yet
  // committed. Throws for two motion commands.
  LineCommands read_commands(std::string_view line) {
    const LexedLine& w = lexed_;
    LineCommands commands;
    commands.modal = modal_;
    for (std::size_t k = 0; k < w.command_count; ++k) {
      const gcode::CommandWord& c = w.commands[k];
      const ModelledCode code = modelled_code(c);
      if (code == ModelledCode::motion) {
        set_motion(c, line, commands);
      } else if (code == ModelledCode::set_position) {
        commands.set_position = true;
      } else if (code == ModelledCode::clear_offsets) {
        commands.clear_offsets = true;
      } else if (code != ModelledCode::none) {
        apply_state_code(code, commands);
        commands.state_codes = true;
      } else if (c.letter == 'G' && c.code10 == 280) {
        commands.home = true;
      } else if (c.letter == 'G' && is_passive_g(c.code10)) {
        commands.state_codes = true;
      } else {
        commands.consumer = true;
        if (c.letter == 'G' && is_other_motion_g(c.code10)) {
          commands.modal.motion = Motion::other;
          commands.modal.other_motion = c;
        }
      }
    }
    return commands;
  }

  // G0 to G3 `c` as the line's motion command; throws for a second one.
  void set_motion(const gcode::CommandWord& c, std::string_view line, LineCommands& commands) {
    if (commands.motion_word != nullptr)
      fail("two motion commands on one line", c.column, line.substr(c.column - 1, c.length));
    commands.motion_word = &c;
    commands.modal.motion = c.code10 == 0    ? Motion::rapid
                            : c.code10 == 10 ? Motion::linear
                            : c.code10 == 20 ? Motion::clockwise
                                             : Motion::counter_clockwise;
  }

  // A modelled code that sets modal state: plane, units, distance modes, G53.
  static void apply_state_code(ModelledCode code, LineCommands& commands) {
    Modal& m = commands.modal;
    switch (code) {
      case ModelledCode::plane_xy:
        m.plane = gcode::plane_xy;
        break;
      case ModelledCode::plane_zx:
        m.plane = gcode::plane_zx;
        break;
      case ModelledCode::plane_yz:
        m.plane = gcode::plane_yz;
        break;
      case ModelledCode::inches:
        m.unit = mm_per_inch;
        break;
      case ModelledCode::millimetres:
        m.unit = 1.0;
        break;
      case ModelledCode::absolute:
        m.absolute = true;
        break;
      case ModelledCode::relative:
        m.absolute = false;
        break;
      case ModelledCode::absolute_arc_centre:
        m.absolute_arc_centre = true;
        break;
      case ModelledCode::relative_arc_centre:
        m.absolute_arc_centre = false;
        break;
      case ModelledCode::machine_coordinates:
        commands.machine_coordinates = true;
        break;
      case ModelledCode::absolute_e:
        m.relative_e = false;
        break;
      case ModelledCode::relative_e:
        m.relative_e = true;
        break;
      default:  // motion, G92 and G92.1: read_commands()
        break;
    }
  }

  // Whether the line moves and whether it matters at all; throws for a lexer problem in a line
  // that matters (or in words that stand alone on a line).
  LineRole line_role(const LineCommands& commands, std::string_view line) {
    const LexedLine& w = lexed_;
    LineRole role;
    role.axis_words = w.has('X') || w.has('Y') || w.has('Z') || w.has('E') || w.has('I') ||
                      w.has('J') || w.has('K') || w.has('R');
    role.motion_line =
        commands.motion_word != nullptr ||
        (!commands.consumer && !commands.set_position && !commands.home && role.axis_words);
    role.relevant = role.motion_line || commands.set_position ||
                    (!commands.consumer && !commands.home && (commands.state_codes || w.has('F')));
    if (role.relevant && w.problem != nullptr)
      fail(w.problem, w.problem_column, line.substr(w.problem_column - 1, w.problem_length));
    if (!role.relevant && w.command_count == 0 && !w.has('F') && w.word_count > 0) {
      // Only words like S, H or D, or letters without numbers on an otherwise empty line.
      if (w.problem != nullptr && !role.axis_words)
        fail(w.problem, w.problem_column, line.substr(w.problem_column - 1, w.problem_length));
    }
    return role;
  }

  // The line's F word into `m`, in the line's units; throws unless it is positive.
  void read_feed(const LineRole& role, Modal& m, std::string_view line) {
    const LexedLine& w = lexed_;
    if (w.state['F' - 'A'] != WordState::value || !(role.relevant || role.motion_line)) return;
    const double f = w.get('F');
    if (!(f > 0.0)) fail("feed must be positive", w.column['F' - 'A'], trim(line));
    m.feed = f * m.unit / seconds_per_minute;
    m.feed_set = true;
  }

  // Where the line's axis words send the tool and E, in machine coordinates; the current
  // position for a line that is no planned move.
  MoveTarget move_target(const LineCommands& commands, bool motion_line) const {
    const LexedLine& w = lexed_;
    const Modal& m = commands.modal;
    MoveTarget target{position_, e_};
    if (!motion_line || !is_planned(m.motion)) return target;
    static constexpr char axis_letters[3] = {'X', 'Y', 'Z'};
    for (int a = 0; a < 3; ++a) {
      if (!w.has(axis_letters[a])) continue;
      const double v = w.get(axis_letters[a]) * m.unit;
      target.position[a] =
          commands.machine_coordinates ? v : (m.absolute ? v + offset_[a] : position_[a] + v);
    }
    if (w.has('E')) {
      const double v = w.get('E') * m.unit;
      target.e = (m.relative_e || !m.absolute) ? e_ + v : v + e_offset_;
    }
    return target;
  }

  // Checks the move the line makes, preparing an arc's centre (prepare_arc()); true when the
  // line moves the tool or E. Throws for a move the reader cannot make.
  bool check_move(const LineCommands& commands, bool motion_line, const MoveTarget& target,
                  std::string_view line) {
    const LexedLine& w = lexed_;
    const Modal& m = commands.modal;
    const bool has_target = w.has('X') || w.has('Y') || w.has('Z') || w.has('E');
    const bool arc_words = w.has('I') || w.has('J') || w.has('K') || w.has('R');
    const bool arc = is_arc(m.motion);
    if (motion_line && m.motion == Motion::none)
      fail("axis words without a motion command", first_axis_column(), trim(line));
    if (motion_line && arc && (has_target || arc_words)) prepare_arc(m, target.position, line);
    if (motion_line && !arc && m.motion != Motion::other && arc_words) {
      const char letter = w.has('I') ? 'I' : w.has('J') ? 'J' : w.has('K') ? 'K' : 'R';
      fail(std::string(1, letter) + " word in a straight move", w.column[letter - 'A'], trim(line));
    }
    // An arc with offsets but no end point is a full circle.
    const bool moves =
        motion_line && m.motion != Motion::other && (has_target || (arc && arc_words));
    if (moves && m.motion != Motion::rapid && !m.feed_set && options_.require_feed) {
      const std::size_t column = commands.motion_word ? commands.motion_word->column : 1;
      fail("move before any feed (F) was set", column, trim(line));
    }
    return moves;
  }

  // Reports the line's command words as events, except the modelled codes, and applies the
  // machine settings among them (M204, M220, M221).
  void report_commands(bool motion_line, std::string_view line) {
    const LexedLine& w = lexed_;
    bool m204 = false;
    for (std::size_t k = 0; k < w.command_count; ++k) {
      const gcode::CommandWord& c = w.commands[k];
      if (modelled_code(c) != ModelledCode::none) continue;
      if (c.letter == 'T' && m204) continue;  // M204's travel acceleration, not a tool change
      if (c.letter == 'M') apply_machine_setting(c.code10);
      m204 = m204 || (c.letter == 'M' && c.code10 == 2040);
      event(c, line);
    }
    if (w.command_count == 0 && !motion_line && !w.has('F') && w.word_count > 0)
      event(code_for_bare_words(), line);
  }

  // The committed line's move into the current run.
  void emit_line_move(const MoveTarget& target) {
    if (!modal_.feed_set && modal_.motion != Motion::rapid && !feed_warned_) {
      feed_warned_ = true;
      warn("move before any feed (F) was set; using the default feed");
    }
    ++summary_.moves;
    if (is_arc(modal_.motion)) {
      ++summary_.arcs;
      emit_arc(target.e);
    } else {
      emit_move(target.position, target.e);
    }
  }

  const char* code_for_bare_words() const {
    static const char* const names[26] = {"A", "B", "C", "D", "E", "F", "G", "H", "I",
                                          "J", "K", "L", "M", "N", "O", "P", "Q", "R",
                                          "S", "T", "U", "V", "W", "X", "Y", "Z"};
    for (int k = 0; k < 26; ++k)
      if (lexed_.state[k] != WordState::absent) return names[k];
    return "N";
  }

  std::size_t first_axis_column() const {
    std::size_t column = 0;
    for (char letter : {'X', 'Y', 'Z', 'E', 'I', 'J', 'K', 'R'}) {
      const int k = letter - 'A';
      if (lexed_.state[k] != WordState::absent && (column == 0 || lexed_.column[k] < column))
        column = lexed_.column[k];
    }
    return column == 0 ? 1 : column;
  }

  // Computes and validates the arc's centre into arc_.
  void prepare_arc(const Modal& m, const Eigen::Vector3d& target, std::string_view line) {
    const LexedLine& w = lexed_;
    static constexpr char offset_letters[3] = {'I', 'J', 'K'};
    const ArcPlane plane = m.plane;
    const char first_letter = offset_letters[plane.first];
    const char second_letter = offset_letters[plane.second];
    const char normal_letter = offset_letters[plane.normal];
    arc_.start = position_;
    arc_.end = target;
    arc_.plane = plane;
    arc_.clockwise = m.motion == Motion::clockwise;
    const double tolerance =
        m.unit == 1.0 ? gcode::radius_tolerance_mm : gcode::radius_tolerance_inch_mm;
    const Eigen::Vector2d p(position_[plane.first], position_[plane.second]);
    const Eigen::Vector2d q(target[plane.first], target[plane.second]);
    if (w.has(normal_letter))
      fail(std::string(1, normal_letter) + " is not an offset in the selected arc plane",
           w.column[normal_letter - 'A'], trim(line));
    const bool offsets = w.has(first_letter) || w.has(second_letter);
    if (w.has('R')) {
      if (offsets) fail("arc with both R and I/J/K", w.column['R' - 'A'], trim(line));
      const double r = w.get('R') * m.unit;
      if (!gcode::arc_centre_from_radius(p, q, r, arc_.clockwise, tolerance, arc_.centre))
        fail((q - p).norm() <= 1e-9 ? "R arc ends where it starts"
                                    : "arc radius too small to reach the end point",
             w.column['R' - 'A'], trim(line));
      return;
    }
    if (!offsets) fail("arc without I, J, K or R", first_axis_column_or_motion(), trim(line));
    const double a = w.has(first_letter) ? w.get(first_letter) * m.unit : 0.0;
    const double b = w.has(second_letter) ? w.get(second_letter) * m.unit : 0.0;
    if (m.absolute_arc_centre)
      arc_.centre = Eigen::Vector2d(a + offset_[plane.first], b + offset_[plane.second]);
    else
      arc_.centre = p + Eigen::Vector2d(a, b);
    const double r0 = (p - arc_.centre).norm();
    const double r1 = (q - arc_.centre).norm();
    const std::size_t column =
        w.has(first_letter) ? w.column[first_letter - 'A'] : w.column[second_letter - 'A'];
    if (r0 <= 0.0) fail("arc with zero radius", column, trim(line));
    if (!gcode::arc_radii_agree(r0, r1, tolerance))
      fail("arc end point is not on the circle (start radius " + std::to_string(r0) +
               " mm, end radius " + std::to_string(r1) + " mm)",
           column, trim(line));
  }

  std::size_t first_axis_column_or_motion() const {
    for (std::size_t k = 0; k < lexed_.command_count; ++k)
      if (lexed_.commands[k].letter == 'G' &&
          (lexed_.commands[k].code10 == 20 || lexed_.commands[k].code10 == 30))
        return lexed_.commands[k].column;
    return first_axis_column();
  }

  void emit_arc(double target_e) {
    arc_points_.clear();
    if (!gcode::tessellate_arc(arc_, options_.arc_chord_tolerance, options_.max_arc_chords,
                               arc_points_))
      fail("arc needs more chords than max_arc_chords", 1, "");
    // E follows the length along the arc.
    double total = 0.0;
    Eigen::Vector3d previous = position_;
    for (const Eigen::Vector3d& p : arc_points_) {
      total += (p - previous).norm();
      previous = p;
    }
    const double e0 = e_;
    const double de = target_e - e0;
    double done = 0.0;
    previous = position_;
    const Eigen::Vector3d start = position_;
    const RunKind kind = classify(start != arc_.end || arc_points_.size() > 1, de);
    account(de, start != arc_.end || arc_points_.size() > 1);
    for (std::size_t k = 0; k < arc_points_.size(); ++k) {
      const Eigen::Vector3d& p = arc_points_[k];
      done += (p - previous).norm();
      previous = p;
      const bool last = k + 1 == arc_points_.size();
      const double e = last ? target_e : e0 + (total > 0.0 ? de * done / total : 0.0);
      append(kind, p, e);
    }
  }

  static RunKind classify(bool moved, double de) {
    if (moved) return de > 0.0 ? RunKind::extrusion : RunKind::travel;
    return de > 0.0 ? RunKind::unretraction : RunKind::retraction;
  }

  void account(double de, bool moved) {
    de *= flow_;
    if (moved && de > 0.0) summary_.extruded += de;
    if (de < 0.0) summary_.retracted -= de;
  }

  // M220 S (feed override), M221 S (flow) and M204 (accelerations, as ParseOptions::m204
  // says); a value that is not a positive number is ignored with a warning.
  void apply_machine_setting(std::int32_t code10) {
    if (code10 == 2200) setting('S', code10, feed_factor_, 0.01);
    if (code10 == 2210) setting('S', code10, flow_, 0.01);
    if (code10 == 2040 && options_.m204 == M204Dialect::klipper) apply_m204_klipper();
    if (code10 == 2040 && options_.m204 == M204Dialect::marlin) apply_m204_marlin();
  }

  // True when `v` is a positive number; warns about the letter otherwise.
  bool accept(char letter, std::int32_t code10, double v) {
    if (std::isfinite(v) && v > 0.0) return true;
    warn(std::string("ignored ") + letter + " of M" + std::to_string(code10 / 10) +
         ": not a positive number");
    return false;
  }

  // Sets `out` to the line's `letter` times `scale` when that is a positive number.
  bool setting(char letter, std::int32_t code10, double& out, double scale) {
    const LexedLine& w = lexed_;
    if (w.state[letter - 'A'] != WordState::value || !accept(letter, code10, w.get(letter)))
      return false;
    out = w.get(letter) * scale;
    return true;
  }

  // Marlin 2.1: each letter sets its kind of move, S both extrusion and travel.
  void apply_m204_marlin() {
    const LexedLine& w = lexed_;
    if (setting('S', 2040, print_acceleration_, modal_.unit))
      travel_acceleration_ = print_acceleration_;
    setting('P', 2040, print_acceleration_, modal_.unit);
    // The lexer reads T as a command (tool change, to 0.1); after M204 it is the travel
    // acceleration.
    for (std::size_t k = 0; k < w.command_count; ++k)
      if (w.commands[k].letter == 'T' && accept('T', 2040, w.commands[k].code10 / 10.0))
        travel_acceleration_ = w.commands[k].code10 / 10.0 * modal_.unit;
    setting('R', 2040, retract_acceleration_, modal_.unit);
  }

  // Klipper's cmd_M204: one acceleration for every move, from S, else from min(P, T) when the
  // line has both. Klipper refuses anything else, a bad value among the letters it reads too,
  // and keeps its acceleration; it never reads R. So a Marlin file's "M204 P800" changes
  // nothing on a Klipper printer.
  void apply_m204_klipper() {
    const LexedLine& w = lexed_;
    double accel = 0.0;
    if (w.has('S')) {
      if (!klipper_value('S', accel)) return;
    } else {
      const gcode::CommandWord* t = nullptr;  // the lexer reads T as a command
      for (std::size_t k = 0; k < w.command_count; ++k)
        if (w.commands[k].letter == 'T') t = &w.commands[k];
      if (!w.has('P') || t == nullptr) {
        warn("M204 needs S, or both P and T, in Klipper; ignored");
        return;
      }
      double p = 0.0;
      if (!klipper_value('P', p) || !accept('T', 2040, t->code10 / 10.0)) return;
      accel = std::min(p, t->code10 / 10.0 * modal_.unit);
    }
    print_acceleration_ = travel_acceleration_ = retract_acceleration_ = accel;
  }

  // The line's `letter` in mm/s^2 when it is a positive number; warns otherwise, also for a
  // letter without a number (Klipper cannot parse it and refuses the command).
  bool klipper_value(char letter, double& out) {
    const LexedLine& w = lexed_;
    const bool number = w.state[letter - 'A'] == WordState::value;
    const double v = number ? w.get(letter) : std::numeric_limits<double>::quiet_NaN();
    if (!accept(letter, 2040, v)) return false;
    out = v * modal_.unit;
    return true;
  }

  void emit_move(const Eigen::Vector3d& target, double target_e) {
    const bool moved = target != position_;
    const double de = target_e - e_;
    if (!moved && de == 0.0) {
      ++summary_.zero_length_moves;
      return;
    }
    const bool deposit = !moved && de > 0.0 && run_open_ && current_.kind == RunKind::extrusion;
    account(de, moved || deposit);
    if (deposit) {
      // E without motion inside a perimeter (slicers write them): deposited at this point of
      // the path, without a stop. A vertex at the same place carries the step in e.
      const double feed = last_.feed;
      append(RunKind::extrusion, target, target_e);
      current_.vertices.back().feed = last_.feed = feed;
      return;
    }
    append(classify(moved, de), target, target_e);
  }

  void append(RunKind kind, const Eigen::Vector3d& p, double e) {
    if (run_open_ && current_.kind != kind) flush_run();
    if (!run_open_) {
      current_.kind = kind;
      current_.vertices.push_back(last_);
      run_open_ = true;
    }
    // Before the new vertex, so that a piece's last vertex is never changed after it left.
    const std::size_t chunk = options_.run_chunk_vertices;
    if (chunk >= 2 && current_.vertices.size() >= chunk) hand_over_piece();
    // Only the flow's excess accumulates, so that at 100 % the vertices carry E exactly.
    flow_excess_ += (e - e_) * (flow_ - 1.0);
    RunVertex v;
    v.position = p;
    v.e = e + flow_excess_;
    v.feed = modal_.feed * feed_factor_;
    v.feed_given = modal_.feed_set;
    v.line = line_no_;
    v.rapid = modal_.motion == Motion::rapid;
    v.acceleration = kind == RunKind::extrusion ? print_acceleration_
                     : kind == RunKind::travel  ? travel_acceleration_
                                                : retract_acceleration_;
    current_.vertices.push_back(v);
    last_ = v;
    position_ = p;
    e_ = e;
  }

  // Hands over the open run's vertices so far as a piece that the next one continues from its
  // last vertex, so that a run of any length is held a piece at a time.
  void hand_over_piece() {
    summary_.vertices += current_.vertices.size() - 1;  // the last one starts the next piece
    current_.continues = true;
    sink_->on_run(std::move(current_));
    current_.vertices.clear();
    current_.continues = false;
    current_.vertices.push_back(last_);
  }

  void flush_run() {
    if (!run_open_) return;
    ++summary_.runs;
    summary_.vertices += current_.vertices.size();
    run_open_ = false;
    sink_->on_run(std::move(current_));
    current_.vertices.clear();
  }

  void apply_set_position() {
    const LexedLine& w = lexed_;
    static constexpr char axis_letters[3] = {'X', 'Y', 'Z'};
    for (int a = 0; a < 3; ++a)
      if (w.state[axis_letters[a] - 'A'] == WordState::value)
        offset_[a] = position_[a] - w.get(axis_letters[a]) * modal_.unit;
    if (w.state['E' - 'A'] == WordState::value) e_offset_ = e_ - w.get('E') * modal_.unit;
  }

  void apply_home() {
    const LexedLine& w = lexed_;
    const bool all = options_.home_all_axes || (!w.has('X') && !w.has('Y') && !w.has('Z'));
    flush_run();
    static constexpr char axis_letters[3] = {'X', 'Y', 'Z'};
    for (int a = 0; a < 3; ++a) {
      if (all || w.has(axis_letters[a])) {
        position_[a] = options_.home_position[a];
        offset_[a] = 0.0;
      }
    }
    last_.position = position_;
    last_.line = line_no_;
  }

  ParseOptions options_;
  std::string file_;
  RunSink* sink_ = nullptr;
  std::string carry_;
  std::size_t line_no_ = 0;
  LexedLine lexed_;

  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();  // machine [mm]
  Eigen::Vector3d offset_ = Eigen::Vector3d::Zero();    // machine minus programmed [mm]
  double e_ = 0.0;                                      // machine E [mm]
  double e_offset_ = 0.0;                               // machine minus programmed E [mm]
  Modal modal_;
  bool feed_warned_ = false;
  double feed_factor_ = 1.0;           // M220 S / 100 [-]
  double flow_ = 1.0;                  // M221 S / 100 [-]
  double flow_excess_ = 0.0;           // E the flow added beyond the file's (vertex e - E) [mm]
  double print_acceleration_ = 0.0;    // M204 P or S (Marlin), 0 before any [mm/s^2]
  double travel_acceleration_ = 0.0;   // M204 T or S (Marlin) [mm/s^2]
  double retract_acceleration_ = 0.0;  // M204 R (Marlin) [mm/s^2]; Klipper: all three alike

  bool run_open_ = false;
  Run current_;
  RunVertex last_;
  ArcGeometry arc_;
  std::vector<Eigen::Vector3d> arc_points_;
  GcodeSummary summary_;
};

GcodeReader::GcodeReader(ParseOptions options) : impl_(std::make_unique<Impl>(options)) {}

GcodeReader::~GcodeReader() = default;

void GcodeReader::begin(const std::string& file_name, RunSink& sink) {
  impl_->begin(file_name, sink);
}

void GcodeReader::feed(const char* data, std::size_t size) {
  impl_->feed(data, size);
}

GcodeSummary GcodeReader::finish() {
  return impl_->finish();
}

GcodeSummary GcodeReader::read(std::istream& in, const std::string& file_name, RunSink& sink) {
  begin(file_name, sink);
  const std::size_t chunk_size = impl_->chunk_size();
  std::vector<char> buffer(chunk_size == 0 ? 1 : chunk_size);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const std::streamsize got = in.gcount();
    if (got > 0) feed(buffer.data(), static_cast<std::size_t>(got));
  }
  if (in.bad()) throw Error(ErrorKind::input, "read error", SourceLocation{file_name, 0, 0, ""});
  return finish();
}

namespace {

class Collector : public RunSink {
 public:
  explicit Collector(GcodeProgram& program) : program_(program) {}
  void on_run(Run&& run) override { program_.runs.push_back(std::move(run)); }
  void on_event(const Event& event) override { program_.events.push_back(event); }

 private:
  GcodeProgram& program_;
};

}  // namespace

GcodeProgram read_gcode(std::istream& in, const std::string& file_name,
                        const ParseOptions& options) {
  GcodeProgram program;
  Collector collector(program);
  GcodeReader reader(options);
  program.summary = reader.read(in, file_name, collector);
  return program;
}

GcodeProgram read_gcode_file(const std::string& path, const ParseOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::input, "cannot open G-code file", SourceLocation{path, 0, 0, ""});
  return read_gcode(in, path, options);
}

}  // namespace steadyfeed
