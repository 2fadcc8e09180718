#include "planner_cli_input.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <vector>

#include "steadyfeed/io/machine_import.hpp"
#include "steadyfeed/io/point_list.hpp"
#include "steadyfeed/plan/error.hpp"

namespace steadyfeed::cli {

namespace {

bool ends_with(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  if (s.size() < n) return false;
  for (std::size_t i = 0; i < n; ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - n + i])) != suffix[i]) return false;
  return true;
}

// Shifts every vertex, then hands the run on; refuses a machine change after planning began.
class TranslatingSink final : public RunSink {
 public:
  TranslatingSink(RunSink& next, const Eigen::Vector3d& offset, std::string name,
                  std::size_t machine_lines_end)
      : next_(&next), offset_(offset), name_(std::move(name)), machine_end_(machine_lines_end) {}
  void on_run(Run&& run) override {
    for (RunVertex& v : run.vertices) v.position += offset_;
    next_->on_run(std::move(run));
  }
  void on_event(const Event& event) override {
    if ((event.code == "M665" || event.code == "M666") && event.line >= machine_end_)
      throw Error(
          ErrorKind::input,
          event.code + (machine_end_ == 0
                            ? " on standard input cannot set the machine: pass the file, or "
                              "the settings with --machine"
                            : " after the first move cannot change the machine being planned; "
                              "put it before the first G0/G1/G2/G3"),
          SourceLocation{name_, event.line, 0, event.text});
    next_->on_event(event);
  }
  void on_warning(const Warning& warning) override { next_->on_warning(warning); }

 private:
  RunSink* next_;
  Eigen::Vector3d offset_;
  std::string name_;
  std::size_t machine_end_;
};

// A progress line on stderr, rewritten at most every quarter second.
class Progress {
 public:
  Progress(bool enabled, std::uint64_t total) : enabled_(enabled), total_(total) {}
  void update(std::uint64_t done, const ProgramTotals& totals, bool final = false) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!final && now - last_ < std::chrono::milliseconds(250)) return;
    last_ = now;
    if (total_ > 0)
      fmt::print(stderr, "\rplanner_cli: {:.1f} of {:.1f} MB ({:.0f}%), {} ticks, {:.1f} s planned",
                 done / 1e6, total_ / 1e6, 100.0 * done / total_, totals.ticks, totals.duration);
    else
      fmt::print(stderr, "\rplanner_cli: {:.1f} MB, {} ticks, {:.1f} s planned", done / 1e6,
                 totals.ticks, totals.duration);
    if (final) fmt::print(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  std::uint64_t total_;
  std::chrono::steady_clock::time_point last_{};
};

GcodeSummary feed_gcode(std::FILE* file, const std::string& name, const Config& config,
                        const Eigen::Vector3d& translate, RunSink& sink, ProgramPlanner& planner,
                        Progress& progress) {
  ParseOptions options = parse_options(config);
  // --translate moves the program, not the machine: G28 must still end at the machine's home.
  options.home_position -= translate;
  GcodeReader reader(options);
  reader.begin(name, sink);
  std::vector<char> chunk(1 << 16);
  std::uint64_t done = 0;
  for (;;) {
    const std::size_t n = std::fread(chunk.data(), 1, chunk.size(), file);
    if (n > 0) {
      reader.feed(chunk.data(), n);
      done += n;
      progress.update(done, planner.totals());
    }
    if (n < chunk.size()) {
      if (std::ferror(file))
        throw Error(ErrorKind::input, std::string("read error: ") + std::strerror(errno),
                    SourceLocation{name, 0, 0, ""});
      break;
    }
  }
  GcodeSummary summary = reader.finish();
  progress.update(done, planner.totals(), true);
  return summary;
}

// Applies KEY=VALUE and records `label` as its source.
void apply_labelled(BuiltConfig& out, const std::string& assignment, const std::string& label) {
  apply_override(out.config, assignment);
  out.sources[assignment.substr(0, assignment.find('='))] = label;
}

}  // namespace

InputKind classify_input(const std::string& input) {
  if (input == "-") return InputKind::gcode_stdin;
  if (input.rfind("demo:", 0) == 0) {
    if (input == "demo:paper-circle") return InputKind::demo_circle;
    if (input == "demo:paper-four-points") return InputKind::demo_four_points;
    throw Error(ErrorKind::usage, "unknown demo '" + input +
                                      "'; the demos are demo:paper-circle and "
                                      "demo:paper-four-points");
  }
  if (ends_with(input, ".csv") || ends_with(input, ".xyz") || ends_with(input, ".txt"))
    return InputKind::points;
  return InputKind::gcode_file;
}

const char* input_kind_name(InputKind kind) {
  switch (kind) {
    case InputKind::gcode_file:
    case InputKind::gcode_stdin:
      return "gcode";
    case InputKind::points:
      return "points";
    case InputKind::demo_circle:
    case InputKind::demo_four_points:
      return "demo";
  }
  return "unknown";
}

std::vector<std::string> demo_overrides(InputKind kind) {
  if (kind == InputKind::demo_circle)
    return {"planner.blend.shape=parabola", "planner.blend.delta=0.45", "planner.speed=5"};
  if (kind == InputKind::demo_four_points)
    return {"planner.blend.shape=parabola", "planner.blend.delta=1", "planner.acceleration=100",
            "planner.speed=10"};
  return {};
}

std::vector<Eigen::Vector3d> demo_points(InputKind kind) {
  if (kind == InputKind::demo_four_points) return {{0, 0, 0}, {30, 0, 0}, {30, 20, 0}, {60, 20, 0}};
  // The paper's section 6.2 circle: a closed 72-gon of radius 20 mm about the origin, z = 0.
  std::vector<Eigen::Vector3d> points;
  constexpr int sides = 72;
  for (int k = 0; k <= sides; ++k) {
    const double a = 2 * M_PI * (k % sides) / sides;
    points.emplace_back(20 * std::cos(a), 20 * std::sin(a), 0);
  }
  return points;
}

std::optional<GcodeSummary> feed_input(const std::string& input, InputKind kind,
                                       const Config& config, ProgramPlanner& planner,
                                       const FeedOptions& options) {
  switch (kind) {
    case InputKind::demo_circle:
    case InputKind::demo_four_points: {
      std::vector<ListedPoint> points;
      for (const Eigen::Vector3d& p : demo_points(kind))
        points.push_back({p + options.translate, points.size() + 1});
      planner.plan_points(points);
      return std::nullopt;
    }
    case InputKind::points: {
      std::ifstream in(input);
      if (!in)
        throw Error(ErrorKind::input,
                    std::string("cannot open point list: ") + std::strerror(errno),
                    SourceLocation{input, 0, 0, ""});
      // A piece at a time: a list of any length is held one window at a time.
      const std::size_t piece = std::max<std::size_t>(planner.settings().window_vertices, 1024);
      read_point_list(in, input, piece, [&](std::vector<ListedPoint>& points, bool more) {
        for (ListedPoint& p : points) p.position += options.translate;
        planner.plan_points(points, more);
      });
      return std::nullopt;
    }
    case InputKind::gcode_stdin: {
      TranslatingSink sink(planner, options.translate, "<stdin>", 0);
      Progress progress(options.progress, 0);
      return feed_gcode(stdin, "<stdin>", config, options.translate, sink, planner, progress);
    }
    case InputKind::gcode_file:
    default: {
      std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(input.c_str(), "rb"),
                                                           &std::fclose);
      if (!file)
        throw Error(ErrorKind::input,
                    std::string("cannot open G-code file: ") + std::strerror(errno),
                    SourceLocation{input, 0, 0, ""});
      std::uint64_t total = 0;
      if (std::fseek(file.get(), 0, SEEK_END) == 0) {
        const long size = std::ftell(file.get());
        if (size > 0) total = static_cast<std::uint64_t>(size);
        std::rewind(file.get());
      }
      TranslatingSink sink(planner, options.translate, input, options.machine_lines_end);
      Progress progress(options.progress, total);
      return feed_gcode(file.get(), input, config, options.translate, sink, planner, progress);
    }
  }
}

BuiltConfig build_config(const ConfigInputs& inputs) {
  BuiltConfig out;
  out.sources = default_sources();
  if (inputs.config_file.empty())
    out.config = default_config();
  else if (inputs.shipped_config)
    out.config = load_config_file(inputs.config_file);
  else
    out.config = load_config_file(inputs.config_file, out.sources);
  if (!inputs.machine_file.empty()) {
    const MachineImport machine = read_machine_file(inputs.machine_file, out.config.machine);
    apply_import(out.config, machine, out.sources);
    out.notes = machine.notes;
  }
  if (inputs.kind == InputKind::gcode_file) {
    // The start block's M665/M666 are what the printer runs last before printing.
    std::ifstream in(inputs.input, std::ios::binary);
    std::size_t first_move = 0;
    if (in) {
      const MachineImport start =
          read_marlin_delta(in, inputs.input, out.config.machine, true, &first_move);
      apply_import(out.config, start, out.sources);
      out.notes.insert(out.notes.end(), start.notes.begin(), start.notes.end());
      out.machine_lines_end = first_move == 0 ? static_cast<std::size_t>(-1) : first_move;
    }
  }
  // The report names what set each value: the demo, a --set, or --format.
  for (const std::string& assignment : demo_overrides(inputs.kind))
    apply_labelled(out, assignment, inputs.input);
  for (const std::string& assignment : inputs.overrides)
    apply_override(out.config, assignment, out.sources);
  if (!inputs.format.empty())
    apply_labelled(out, "output.format=" + inputs.format, "--format " + inputs.format);
  validate_config(out.config, out.sources);
  return out;
}

}  // namespace steadyfeed::cli
