// libFuzzer target for the G-code reader.
//
// Input: byte 0 chooses the options (bit 0 skip_malformed, bit 1 require_feed, bits 2-3 the arc
// chord tolerance, bits 4-7 seed the chunk sizes); the remaining bytes are the G-code text.
//
// The text is read twice: by read_gcode() in one piece and through the push interface in small
// pieces of random size. Findings (trap): an exception other than steadyfeed::Error, any exception
// under skip_malformed, the two readings disagreeing, or output that breaks what gcode.hpp
// documents (finite vertices, feed > 0, run kinds, summary counts, program order).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_finding.hpp"
#include "steadyfeed/io/gcode.hpp"
#include "steadyfeed/plan/error.hpp"

const char* const steadyfeed::fuzz::target_name = "fuzz_gcode";

namespace {

using steadyfeed::fuzz::finding;
using steadyfeed::fuzz::require;

using steadyfeed::Event;
using steadyfeed::GcodeSummary;
using steadyfeed::Run;
using steadyfeed::RunKind;
using steadyfeed::RunVertex;

// Largest number of chords per arc: keeps one input fast without changing what is checked.
constexpr std::size_t max_arc_chords = 20000;
// Longest piece handed to GcodeReader::feed() [bytes].
constexpr std::size_t max_piece = 17;

// Everything one reading produced.
struct Outcome {
  bool failed = false;
  std::string error;  // Error::what() when failed
  std::vector<Run> runs;
  std::vector<Event> events;
  std::size_t warnings_seen = 0;
  GcodeSummary summary;
};

class Collector : public steadyfeed::RunSink {
 public:
  explicit Collector(Outcome& out) : out_(out) {}
  void on_run(Run&& run) override { out_.runs.push_back(std::move(run)); }
  void on_event(const Event& event) override { out_.events.push_back(event); }
  void on_warning(const steadyfeed::Warning&) override { ++out_.warnings_seen; }

 private:
  Outcome& out_;
};

// Small deterministic generator for the piece sizes.
class PieceSizes {
 public:
  explicit PieceSizes(std::uint32_t seed) : state_(seed * 2654435761u + 1u) {}
  std::size_t next() {
    state_ ^= state_ << 13;
    state_ ^= state_ >> 17;
    state_ ^= state_ << 5;
    return state_ % (max_piece + 1);  // 0 included: an empty piece must be harmless
  }

 private:
  std::uint32_t state_;
};

Outcome read_whole(const std::string& text, const steadyfeed::ParseOptions& options) {
  Outcome out;
  std::istringstream in(text);
  try {
    steadyfeed::GcodeProgram program = steadyfeed::read_gcode(in, "fuzz.gcode", options);
    out.runs = std::move(program.runs);
    out.events = std::move(program.events);
    out.summary = std::move(program.summary);
    out.warnings_seen = out.summary.warnings.size();
  } catch (const steadyfeed::Error& e) {
    out.failed = true;
    out.error = e.what();
  } catch (const std::exception& e) {
    finding(std::string("read_gcode threw a non-Error exception: ") + e.what());
  } catch (...) {
    finding("read_gcode threw a non-std exception");
  }
  return out;
}

Outcome read_in_pieces(const std::string& text, const steadyfeed::ParseOptions& options,
                       std::uint32_t seed) {
  Outcome out;
  Collector sink(out);
  PieceSizes sizes(seed);
  try {
    steadyfeed::GcodeReader reader(options);
    reader.begin("fuzz.gcode", sink);
    std::size_t at = 0;
    while (at < text.size()) {
      const std::size_t n = std::min(sizes.next(), text.size() - at);
      reader.feed(text.data() + at, n);
      at += n;
    }
    out.summary = reader.finish();
  } catch (const steadyfeed::Error& e) {
    out.failed = true;
    out.error = e.what();
  } catch (const std::exception& e) {
    finding(std::string("GcodeReader threw a non-Error exception: ") + e.what());
  } catch (...) {
    finding("GcodeReader threw a non-std exception");
  }
  return out;
}

bool finite(const RunVertex& v) {
  return v.position.allFinite() && std::isfinite(v.e) && std::isfinite(v.feed);
}

bool same_vertex(const RunVertex& a, const RunVertex& b) {
  return a.position == b.position && a.e == b.e && a.feed == b.feed && a.line == b.line &&
         a.rapid == b.rapid;
}

void check_run(const Run& run, std::size_t lines) {
  require(run.vertices.size() >= 2, "a run has fewer than 2 vertices");
  for (std::size_t k = 0; k < run.vertices.size(); ++k) {
    const RunVertex& v = run.vertices[k];
    require(finite(v), "a vertex has a non-finite position, e or feed");
    require(v.line <= lines, "a vertex line is beyond the last line");
    // A run's first vertex may be the program start or a homed position, which no move with a
    // feed ends at; every later vertex ends a move.
    if (k == 0) {
      require(v.feed >= 0, "a run's first vertex has a negative feed");
      continue;
    }
    require(v.feed > 0, "a move vertex has feed <= 0");
    const RunVertex& p = run.vertices[k - 1];
    require(v.line >= 1, "a move vertex has line 0");
    require(v.line >= p.line, "vertex lines are not in program order");
    const bool moves = v.position != p.position;
    switch (run.kind) {
      case RunKind::extrusion:
        // E without motion inside an extrusion run is deposited in place: a vertex at the
        // same position whose e is higher, never the run's first move.
        require(moves || (v.e > p.e && k >= 2), "an extrusion move has neither motion nor E");
        require(v.e >= p.e, "an extrusion run has decreasing e");
        break;
      case RunKind::travel:
        require(moves, "a travel move has no XYZ motion");
        require(v.e <= p.e, "a travel run has increasing e");
        break;
      case RunKind::retraction:
        require(!moves, "a retraction moves XYZ");
        require(v.e < p.e, "a retraction move does not decrease e");
        break;
      case RunKind::unretraction:
        require(!moves, "an unretraction moves XYZ");
        require(v.e > p.e, "an unretraction move does not increase e");
        break;
    }
  }
  if (run.kind == RunKind::extrusion)
    require(run.vertices.back().e > run.vertices.front().e, "an extrusion run has no E advance");
}

void check_outcome(const Outcome& out, bool lenient) {
  if (out.failed) return;
  const GcodeSummary& s = out.summary;
  require(s.runs == out.runs.size(), "summary.runs differs from the runs handed over");
  require(s.events == out.events.size(), "summary.events differs from the events handed over");
  require(out.warnings_seen == s.warnings.size(), "on_warning calls differ from summary.warnings");
  std::size_t vertices = 0;
  for (const Run& run : out.runs) vertices += run.vertices.size();
  require(s.vertices == vertices, "summary.vertices differs from the vertices handed over");
  std::map<std::string, std::size_t> by_code;
  for (const Event& e : out.events) {
    ++by_code[e.code];
    require(e.line >= 1 && e.line <= s.lines, "an event line is out of range");
  }
  require(by_code == s.events_by_code, "summary.events_by_code differs from the events");
  require(s.arcs <= s.moves, "more arcs than moves");
  if (!lenient) require(s.skipped_lines == 0, "lines skipped without skip_malformed");
  require(s.extruded >= 0 && s.retracted >= 0, "negative or NaN extruded/retracted total");
  require(std::isfinite(s.final_e), "final_e is not finite");
  for (std::size_t r = 0; r < out.runs.size(); ++r) {
    check_run(out.runs[r], s.lines);
    if (r > 0 && out.runs[r].vertices.size() >= 2 && !out.runs[r - 1].vertices.empty())
      require(out.runs[r].vertices[1].line >= out.runs[r - 1].vertices.back().line,
              "runs are not in program order");
  }
}

void compare(const Outcome& a, const Outcome& b) {
  require(a.failed == b.failed, "reading in pieces changes whether the text is accepted");
  if (a.failed) {
    if (a.error != b.error)
      finding("reading in pieces changes the error: '" + a.error + "' vs '" + b.error + "'");
    return;
  }
  require(a.runs.size() == b.runs.size(), "reading in pieces changes the run count");
  for (std::size_t r = 0; r < a.runs.size(); ++r) {
    const Run& x = a.runs[r];
    const Run& y = b.runs[r];
    require(x.kind == y.kind && x.vertices.size() == y.vertices.size(),
            "reading in pieces changes a run");
    for (std::size_t k = 0; k < x.vertices.size(); ++k)
      require(same_vertex(x.vertices[k], y.vertices[k]), "reading in pieces changes a vertex");
  }
  require(a.events.size() == b.events.size(), "reading in pieces changes the event count");
  for (std::size_t i = 0; i < a.events.size(); ++i)
    require(a.events[i].code == b.events[i].code && a.events[i].line == b.events[i].line &&
                a.events[i].text == b.events[i].text,
            "reading in pieces changes an event");
  const GcodeSummary& s = a.summary;
  const GcodeSummary& t = b.summary;
  require(s.lines == t.lines && s.moves == t.moves && s.arcs == t.arcs &&
              s.zero_length_moves == t.zero_length_moves && s.skipped_lines == t.skipped_lines,
          "reading in pieces changes the summary counts");
  require(s.warnings.size() == t.warnings.size(), "reading in pieces changes the warning count");
  for (std::size_t i = 0; i < s.warnings.size(); ++i)
    require(
        s.warnings[i].line == t.warnings[i].line && s.warnings[i].message == t.warnings[i].message,
        "reading in pieces changes a warning");
  require(s.extruded == t.extruded && s.retracted == t.retracted && s.final_e == t.final_e,
          "reading in pieces changes the E totals");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t control = data[0];
  static constexpr double arc_tolerances[4] = {0.002, 0.05, 1e-5, 1.0};
  steadyfeed::ParseOptions options;
  options.skip_malformed = (control & 1u) != 0;
  options.require_feed = (control & 2u) != 0;
  options.arc_chord_tolerance = arc_tolerances[(control >> 2) & 3u];
  options.max_arc_chords = max_arc_chords;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);

  const Outcome whole = read_whole(text, options);
  if (options.skip_malformed && whole.failed)
    finding("read_gcode threw under skip_malformed: " + whole.error);
  check_outcome(whole, options.skip_malformed);
  const Outcome pieces = read_in_pieces(
      text, options, static_cast<std::uint32_t>(control >> 4) + static_cast<std::uint32_t>(size));
  compare(whole, pieces);
  return 0;
}
