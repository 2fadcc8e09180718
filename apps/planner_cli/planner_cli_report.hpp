#pragma once
// planner_cli's tick sink: forwards ticks to the setpoint writer and, when asked, to the plot;
// prints warnings; collects what the JSON report needs.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "plot_collector.hpp"
#include "steadyfeed/io/config.hpp"
#include "steadyfeed/io/gcode.hpp"
#include "steadyfeed/io/program.hpp"

namespace steadyfeed::cli {

// Warnings printed to stderr before the rest are only counted [count].
inline constexpr std::size_t printed_warnings = 20;

// Fans the tick stream out and keeps run statistics and warnings for the report.
class CliSink final : public TickSink {
 public:
  // `writer` receives every tick; `plot` may be null; runs and the warnings past the printed
  // ones are kept only if `keep_runs` (for the report), so that memory does not grow with the
  // file otherwise.
  CliSink(TickSink& writer, PlotCollector* plot, bool keep_runs, std::string input_name);

  void on_tick(const TickRecord& record) override {
    writer_->on_tick(record);
    if (plot_) plot_->add(record);
  }
  void on_run(const RunStats& stats) override;
  void on_warning(const Warning& warning) override;

  // Prints "... and N more warnings" if some were not printed.
  void print_warning_tail() const;

  // Per-run statistics (empty unless keep_runs).
  const std::vector<RunStats>& runs() const noexcept { return runs_; }
  // Every warning if keep_runs, else the printed ones.
  const std::vector<Warning>& warnings() const noexcept { return warnings_; }
  // Largest ripple over runs [-].
  double max_ripple() const noexcept { return max_ripple_; }
  // Largest corner deviation [mm].
  double max_deviation() const noexcept { return max_deviation_; }
  // Peaks over the program [mm/s], [mm/s^2].
  const Eigen::Vector3d& peak_joint_velocity() const noexcept { return peak_qd_; }
  const Eigen::Vector3d& peak_joint_acceleration() const noexcept { return peak_qdd_; }
  // Largest RunStats::peak_joint_jerk over the runs, per joint [mm/s^3].
  const Eigen::Vector3d& peak_joint_jerk() const noexcept { return peak_jerk_; }

 private:
  TickSink* writer_;
  PlotCollector* plot_;
  bool keep_runs_;
  std::string input_name_;
  std::vector<RunStats> runs_;
  std::vector<Warning> warnings_;
  std::size_t warning_count_ = 0;
  double max_ripple_ = 0, max_deviation_ = 0;
  Eigen::Vector3d peak_qd_ = Eigen::Vector3d::Zero(), peak_qdd_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d peak_jerk_ = Eigen::Vector3d::Zero();
};

// What the report describes besides the sink's collections.
struct ReportInputs {
  std::string input;                       // INPUT as given
  std::string input_kind;                  // gcode, points, demo
  std::string config_file;                 // configuration file used, empty for built-in defaults
  std::vector<std::string> overrides;      // --set arguments in order
  std::string output;                      // -o argument
  std::string format;                      // csv or bin
  bool strict = false;                     // --strict
  std::optional<GcodeSummary> gcode;       // reader summary for G-code input
  std::string machine_file;                // --machine argument, empty if none
  ConfigSources sources;                   // where every setting came from
  std::vector<std::string> machine_notes;  // machine file values not modelled
};

// Writes the JSON report; throws OutputError when it cannot be written.
void write_report(const std::string& path, const ReportInputs& inputs, const Config& config,
                  const Machine& machine, const ProgramTotals& totals, const CliSink& sink);

}  // namespace steadyfeed::cli
