#include "planner_cli_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <utility>

#include "steadyfeed/io/setpoint_writer.hpp"

namespace steadyfeed::cli {

CliSink::CliSink(TickSink& writer, PlotCollector* plot, bool keep_runs, std::string input_name)
    : writer_(&writer), plot_(plot), keep_runs_(keep_runs), input_name_(std::move(input_name)) {}

void CliSink::on_run(const RunStats& stats) {
  if (plot_) plot_->on_run(stats);
  max_ripple_ = std::max(max_ripple_, stats.ripple);
  max_deviation_ = std::max(max_deviation_, stats.max_deviation);
  peak_qd_ = peak_qd_.cwiseMax(stats.peak_joint_velocity);
  peak_qdd_ = peak_qdd_.cwiseMax(stats.peak_joint_acceleration);
  peak_jerk_ = peak_jerk_.cwiseMax(stats.peak_joint_jerk);
  if (keep_runs_) runs_.push_back(stats);
}

void CliSink::on_warning(const Warning& warning) {
  ++warning_count_;
  if (warning_count_ <= printed_warnings) {
    if (warning.line > 0)
      fmt::print(stderr, "{}:{}: warning: {}\n", input_name_, warning.line, warning.message);
    else
      fmt::print(stderr, "{}: warning: {}\n", input_name_, warning.message);
  }
  if (keep_runs_ || warning_count_ <= printed_warnings) warnings_.push_back(warning);
}

void CliSink::print_warning_tail() const {
  if (warning_count_ > printed_warnings)
    fmt::print(stderr, "{}: ... and {} more warnings (all are in --report)\n", input_name_,
               warning_count_ - printed_warnings);
}

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

nlohmann::json run_json(const RunStats& r) {
  nlohmann::json j;
  j["index"] = r.index;
  j["kind"] = to_string(r.kind);
  j["inserted"] = r.inserted;
  j["first_line"] = r.first_line;
  j["last_line"] = r.last_line;
  j["vertices"] = r.vertices;
  j["paths"] = r.paths;
  j["polyline_length_mm"] = r.polyline_length;
  j["length_mm"] = r.length;
  j["speed_mm_s"] = r.speed;
  j["peak_speed_mm_s"] = r.peak_speed;
  j["start_time_s"] = r.start_time;
  j["duration_s"] = r.duration;
  j["ticks"] = r.ticks;
  j["ripple"] = r.ripple;
  j["cruise_ticks"] = r.cruise_ticks;
  j["max_deviation_mm"] = r.max_deviation;
  j["blended_corners"] = r.blended;
  j["capped_blends"] = r.capped;
  j["exact_stops"] = r.stops;
  j["peak_joint_velocity_mm_s"] = vec(r.peak_joint_velocity);
  j["peak_joint_acceleration_mm_s2"] = vec(r.peak_joint_acceleration);
  j["peak_joint_jerk_mm_s3"] = vec(r.peak_joint_jerk);  // cruise ticks, see RunStats
  j["peak_joint_velocity_time_s"] = r.peak_velocity_time;
  j["peak_joint_acceleration_time_s"] = r.peak_acceleration_time;
  j["limit_exceeded_ticks"] = r.limit_exceeded_ticks;
  j["speed_used_mm_s"] = r.speed_used;
  j["at_feed_length_mm"] = r.at_feed_length;
  j["at_feed_share"] = r.length > 0 ? r.at_feed_length / r.length : 0.0;
  j["speed_dip_count"] = r.dip_count;  // speed_dips holds the deepest RunStats::max_dips
  nlohmann::json dips = nlohmann::json::array();
  for (const SpeedDip& d : r.dips)
    dips.push_back({{"line", d.line},
                    {"speed_mm_s", d.speed},
                    {"requested_mm_s", d.requested},
                    {"binding_limit", d.limit},
                    {"binding_joint", d.joint},
                    {"position_mm", vec(d.position)}});
  j["speed_dips"] = std::move(dips);
  if (r.scanned) {
    j["feasibility"] = {{"max_feasible_speed_mm_s", r.max_feasible_speed},
                        {"binding_limit", r.binding_limit},
                        {"binding_joint", r.binding_joint},
                        {"binding_line", r.binding_line},
                        {"binding_position_mm", vec(r.binding_position)},
                        {"feasible", r.feasible},
                        {"speed_lowered", r.lowered},
                        {"slow_corners", r.slow_corners}};
  } else {
    j["feasibility"] = nullptr;
  }
  return j;
}

}  // namespace

void write_report(const std::string& path, const ReportInputs& inputs, const Config& config,
                  const Machine& machine, const ProgramTotals& totals, const CliSink& sink) {
  nlohmann::json report;
  report["program"] = "planner_cli";
  report["input"] = {{"name", inputs.input}, {"kind", inputs.input_kind}};
  report["config_file"] = inputs.config_file;
  report["overrides"] = inputs.overrides;
  report["output"] = {
      {"file", inputs.output},
      {"format", inputs.format},
      {"columns", std::vector<std::string>(setpoint_columns.begin(), setpoint_columns.end())}};
  report["strict"] = inputs.strict;
  nlohmann::json settings = nlohmann::json::object();
  for (const auto& [key, value] : flatten(config)) settings[key] = value;
  report["settings"] = settings;
  report["machine_file"] = inputs.machine_file;
  nlohmann::json sources = nlohmann::json::object();
  for (const auto& [key, source] : inputs.sources) sources[key] = source;
  report["sources"] = sources;
  report["machine_notes"] = inputs.machine_notes;
  // The limits the planner keeps, named by the keys that set them.
  const bool delta = machine.kind == Kinematics::delta;
  report["limits"] = {
      {delta ? "max_joint_velocity_mm_s" : "max_speed_mm_s", tick_speed_limit(machine)},
      {delta ? "max_joint_acceleration_mm_s2" : "max_acceleration_mm_s2",
       tick_acceleration_limit(machine)},
      {"applies_to", delta ? "carriages (per joint)" : "tool (speed and acceleration norms)"}};
  report["totals"] = {
      {"runs", totals.runs},
      {"skipped_runs", totals.skipped_runs},
      {"ticks", totals.ticks},
      {"path_length_mm", totals.length},
      {"extrusion_length_mm", totals.extrusion_length},
      {"extrusion_at_feed_share", totals.extrusion_length > 0
                                      ? totals.extrusion_at_feed_length / totals.extrusion_length
                                      : 0.0},
      {"speed_dips", totals.dips},
      {"capped_blends", totals.capped_blends},
      {"duration_s", totals.duration},
      {"warnings", totals.warnings},
      {"limit_exceeded_ticks", totals.limit_exceeded_ticks},
      {"max_ripple", sink.max_ripple()},
      {"max_deviation_mm", sink.max_deviation()},
      {"peak_joint_velocity_mm_s", vec(sink.peak_joint_velocity())},
      {"peak_joint_acceleration_mm_s2", vec(sink.peak_joint_acceleration())},
      {"peak_joint_jerk_mm_s3", vec(sink.peak_joint_jerk())}};
  if (inputs.gcode) {
    const GcodeSummary& g = *inputs.gcode;
    report["gcode"] = {{"lines", g.lines},
                       {"moves", g.moves},
                       {"arcs", g.arcs},
                       {"zero_length_moves", g.zero_length_moves},
                       {"skipped_lines", g.skipped_lines},
                       {"runs", g.runs},
                       {"vertices", g.vertices},
                       {"events", g.events},
                       {"extruded_mm", g.extruded},
                       {"retracted_mm", g.retracted},
                       {"final_e_mm", g.final_e}};
  }
  // Runs and warnings are written one at a time after the rest, each on one line: a slicer
  // program has tens of thousands of runs, and a JSON document holding them all took about
  // 7 kB per run (190 MB for bp_case), where the program itself needs a few MB.
  std::string head = report.dump(2);  // "{\n  ...\n}"
  head.resize(head.size() - 2);       // drop "\n}" to append the arrays
  FileOutput file(path);
  try {
    file.write(head.data(), head.size());
    const auto write_array = [&](const char* name, std::size_t count, const auto& element) {
      const std::string open = std::string(",\n  \"") + name + "\": [";
      file.write(open.data(), open.size());
      for (std::size_t i = 0; i < count; ++i) {
        const std::string text = (i == 0 ? "\n    " : ",\n    ") + element(i).dump();
        file.write(text.data(), text.size());
      }
      file.write("\n  ]", 4);
    };
    write_array("runs", sink.runs().size(),
                [&](std::size_t i) { return run_json(sink.runs()[i]); });
    write_array("warnings", sink.warnings().size(), [&](std::size_t i) {
      const Warning& w = sink.warnings()[i];
      return nlohmann::json{{"line", w.line}, {"message", w.message}};
    });
    file.write("\n}\n", 3);
    file.close();
  } catch (...) {
    file.discard();
    throw;
  }
}

}  // namespace steadyfeed::cli
