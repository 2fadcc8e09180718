#pragma once
// G-code front end: reads RepRap/Marlin slicer output and RS274NGC basics into runs of vertices.
//
// Example:
//   steadyfeed::ParseOptions options;
//   options.arc_chord_tolerance = 0.001;
//   const steadyfeed::GcodeProgram program = steadyfeed::read_gcode_file("part.gcode", options);
//   for (const steadyfeed::Run& run : program.runs)
//     if (run.kind == steadyfeed::RunKind::extrusion) plan(run.vertices);
//
// Semantic choices (the dialects disagree; these are ours):
// - E is relative iff G91 or M83 is active (Marlin, Klipper), so G91 also makes E relative even
//   after M82, and G90 does not undo M83 (unlike Smoothieware).
// - Output positions and E are machine values: G92 changes an offset between the programmed and
//   the machine value and never moves. G92 E0 therefore does not reset RunVertex::e, which is
//   cumulative over the program. G92.1 clears all offsets.
// - G20 scales X Y Z, I J K, R, F and E by 25.4 (RS274 has no E; Marlin scales it too).
// - G28 homes the named axes (all of X Y Z when none is named; all of them always with
//   ParseOptions::home_all_axes): their machine position becomes ParseOptions::home_position
//   (0 by default) and their G92 offset is cleared. It ends the current run and is also reported
//   as an event. The position before any G28 or motion is taken as the origin.
// - G0 and G1 are the same for E and F (the printer reading); G0 vertices carry rapid = true and
//   the modal F, so a CNC planner may substitute its rapid speed.
// - Arcs follow RS274NGC: G17 arcs in XY (I J), G18 in ZX (K I, counter-clockwise seen from +Y),
//   G19 in YZ (J K); the axis normal to the plane moves linearly (helix). I J K are relative to
//   the start unless G90.1. R > 0 is the arc of at most 180 degrees, R < 0 the longer one. An
//   end point equal to the start with I J K is a full circle; with R it is an error. End radius
//   and start radius must agree by LinuxCNC's rule; within it, the radius varies linearly with
//   the angle so that the last vertex is exactly the programmed end point.
// - Comments: ';' to end of line and '(...)'. An unclosed '(' comments out the rest of the line
//   and adds a warning. '#' starts a parameter line in RS274NGC; such a line is an event, as are
//   O-word lines and Klipper extended commands (GET_POSITION, DICTIONARY ...). A '%' line is a
//   program marker and is ignored. A leading '/' (block delete) is ignored; the line runs.
// - Bracketed constant expressions in a word ("I[25.00 - [0.0101 * sqrt[2]]]") are evaluated
//   (+ - * / **, unary minus, sqrt abs sin cos tan asin acos atan exp ln round fix fup, angles
//   in degrees as in RS274NGC). A '#' parameter inside a motion word cannot be evaluated: error.
// - Letters without a number are accepted in non-motion commands (M84 E, G28 X Z). In motion,
//   G92 and modal-state lines they are an error, as are bad numbers and stray characters.
// - A motion without any F seen yet uses ParseOptions::default_feed with one warning (printers
//   start like that); with ParseOptions::require_feed it is an error, as in LinuxCNC.
// - A "*nn" checksum is verified whenever present (XOR of all bytes before '*').
// - A move counts as XYZ motion when any coordinate changes at all (no epsilon); a move that
//   changes neither XYZ nor E is dropped and counted. An arc with offsets but no end words is a
//   full circle. Chords of an arc span at most 90 degrees whatever the tolerance.
// - A Klipper extended command is a first word of two or more letters, digits or '_' that
//   contains '_' or is upper case with at least four characters; the rest of its line is text.
//   M117, M118, M23, M28, M32, M33, M36 and M928 also take the rest of the line as text.
// - G53 on a line takes its X Y Z as absolute machine coordinates. Other work offsets (G54..,
//   G10 L2), probing (G31, G38), canned cycles and splines are events, not motion; axis-only
//   lines after a G5.x, G33, G38.x, G73, G76 or G81..G89 are events of that command.
// - Events do not split runs; events are handed over as they are read, so an event may reach the
//   sink before the run that contains vertices from earlier lines. Order by line when merging.

#include <cstddef>
#include <cstdint>
#include <istream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace steadyfeed {

// What a run of consecutive moves does with the extruder.
enum class RunKind {
  extrusion,     // XYZ motion with increasing E
  travel,        // XYZ motion with E constant or decreasing (a wipe retracts while moving)
  retraction,    // E decreases, XYZ does not move
  unretraction,  // E increases, XYZ does not move
};

// The kind's name as spelled in the enum, for messages and reports; never null.
constexpr const char* to_string(RunKind kind) noexcept {
  switch (kind) {
    case RunKind::extrusion:
      return "extrusion";
    case RunKind::travel:
      return "travel";
    case RunKind::retraction:
      return "retraction";
    case RunKind::unretraction:
      return "unretraction";
  }
  return "unknown";
}

// One vertex of a run: the state at the end of one (piece of a) move.
struct RunVertex {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // machine position [mm]
  double e = 0.0;     // machine extruder position, cumulative over the program [mm]
  double feed = 0.0;  // feed of the move ending here: modal F times M220 [mm/s]
  // Tangential acceleration of the move ending here from M204 (ParseOptions::m204: Marlin's P
  // or S for extrusion, T or S for travel, R for retraction; Klipper's S or min(P, T) for
  // all), 0 when the file set none [mm/s^2].
  double acceleration = 0.0;
  std::size_t line = 0;     // 1-based source line of that move; 0 for the program start
  bool rapid = false;       // the move ending here was a G0
  bool feed_given = false;  // the file had set F by this move (feed is the default otherwise)
};

// Consecutive moves of one kind. The first vertex is where the run starts (the end of the
// previous move), so a run of n moves has n + 1 vertices; an arc counts one move per chord.
struct Run {
  RunKind kind = RunKind::travel;   // what the extruder does
  std::vector<RunVertex> vertices;  // in program order, at least 2
  // More of this run follows: the next run handed over continues it, starting at this one's
  // last vertex (ParseOptions::run_chunk_vertices) [-].
  bool continues = false;

  // Extruder advance per XYZ length, (e_last - e_first) / length() [mm/mm]; 0 for no length.
  double extrusion_per_mm() const;
  // XYZ polyline length [mm].
  double length() const;
};

// A command the front end does not turn into motion, kept in program order.
struct Event {
  std::string code;      // normalised command: "M104", "G28", "T0", "M862.3", "GET_POSITION", "#"
  std::size_t line = 0;  // 1-based source line
  std::string text;      // the whole source line without its line end
};

// Something the reader accepted or skipped but that deserves attention.
struct Warning {
  std::size_t line = 0;  // 1-based source line, 0 for the whole file
  std::string message;   // what happened
};

// Which firmware's reading of M204 the file's accelerations follow: slicers write Marlin's
// letters, and Klipper reads the same line differently.
enum class M204Dialect {
  // Marlin 2.1: P (or S) sets extrusion, T (or S) travel, R retraction; each letter alone too.
  marlin,
  // Klipper (toolhead.py cmd_M204): S, else min(P, T) when both are given, sets every move;
  // P or T alone, or R, is refused with a warning and changes nothing.
  klipper,
};

// Reader settings.
struct ParseOptions {
  // Largest distance between an arc and its chords [mm].
  double arc_chord_tolerance = 0.002;
  // Skip malformed lines with a warning instead of throwing.
  bool skip_malformed = false;
  // Feed used until the program sets one [mm/s].
  double default_feed = 25.0;
  // Treat a G1/G2/G3 before any F as an error (LinuxCNC) instead of warning.
  bool require_feed = false;
  // Bytes read from the stream at a time [bytes]; small values only make sense in tests.
  std::size_t chunk_size = 64 * 1024;
  // Longest run handed over at once: a longer run comes in pieces of this many vertices, each
  // but the last marked Run::continues; 0 hands over whole runs [count].
  std::size_t run_chunk_vertices = 0;
  // Largest number of chords one arc may become; guards against absurd radii [count].
  std::size_t max_arc_chords = 1000000;
  // Machine position of each axis after G28 homes it (a delta's top, Klipper's Cartesian
  // position_endstop) [mm].
  Eigen::Vector3d home_position = Eigen::Vector3d::Zero();
  // G28 homes all axes whatever it names (a delta's towers home together) [-].
  bool home_all_axes = false;
  // Letters of M204, key gcode.m204: marlin or klipper (see M204Dialect). A Klipper
  // printer.cfg import sets klipper [-].
  M204Dialect m204 = M204Dialect::marlin;
};

// Counts and totals of one read.
struct GcodeSummary {
  std::size_t lines = 0;              // physical lines [count]
  std::size_t moves = 0;              // executed G0/G1/G2/G3 moves with a target [count]
  std::size_t arcs = 0;               // G2/G3 moves among them [count]
  std::size_t zero_length_moves = 0;  // moves that changed neither XYZ nor E, dropped [count]
  std::size_t skipped_lines = 0;      // malformed lines skipped under skip_malformed [count]
  std::size_t runs = 0;               // runs handed to the sink [count]
  std::size_t vertices = 0;           // vertices in those runs [count]
  std::size_t events = 0;             // events handed to the sink [count]
  std::map<std::string, std::size_t> events_by_code;  // event count per Event::code
  std::vector<Warning> warnings;                      // every warning, in order
  double extruded = 0.0;   // sum of E advance over moves with XYZ motion [mm]
  double retracted = 0.0;  // sum of E decrease over all moves [mm]
  double final_e = 0.0;    // machine E at the end, cumulative [mm]
};

// Receives the reader's output as soon as each piece is complete.
class RunSink {
 public:
  virtual ~RunSink() = default;
  // A complete run; the sink may move from it.
  virtual void on_run(Run&& run) = 0;
  // A command kept as an event.
  virtual void on_event(const Event& event) { (void)event; }
  // A warning (also collected in GcodeSummary::warnings).
  virtual void on_warning(const Warning& warning) { (void)warning; }
};

// Streaming G-code reader: memory grows with the vertices of the open run, not with the file,
// and with ParseOptions::run_chunk_vertices not even with the run.
//
// Example:
//   struct Count : steadyfeed::RunSink { void on_run(steadyfeed::Run&& r) override { ++n; }
//                                        std::size_t n = 0; } sink;
//   steadyfeed::GcodeReader reader;
//   const steadyfeed::GcodeSummary summary = reader.read(file, "part.gcode", sink);
class GcodeReader {
 public:
  // A reader with the given settings.
  explicit GcodeReader(ParseOptions options = {});
  ~GcodeReader();
  GcodeReader(const GcodeReader&) = delete;
  GcodeReader& operator=(const GcodeReader&) = delete;

  // Reads the whole stream in chunks of options.chunk_size, then calls finish(). Throws Error
  // (ErrorKind::input) with file, line, column and text unless skip_malformed.
  GcodeSummary read(std::istream& in, const std::string& file_name, RunSink& sink);

  // Push interface: start a file, hand over bytes in any pieces, then finish.
  void begin(const std::string& file_name, RunSink& sink);
  // Parses every line completed by these bytes.
  void feed(const char* data, std::size_t size);
  // Parses a last line without line end, hands over the open run and returns the summary.
  GcodeSummary finish();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

// Everything read from one file, held in memory.
struct GcodeProgram {
  std::vector<Run> runs;      // in program order
  std::vector<Event> events;  // in program order
  GcodeSummary summary;       // counts and totals
};

// Reads a whole stream into memory; file_name is only used in messages.
GcodeProgram read_gcode(std::istream& in, const std::string& file_name,
                        const ParseOptions& options = {});
// Reads a whole file into memory. Throws Error (ErrorKind::input) if it cannot be opened.
GcodeProgram read_gcode_file(const std::string& path, const ParseOptions& options = {});

}  // namespace steadyfeed
