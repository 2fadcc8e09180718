#pragma once
// Collects what --plot draws from the tick stream, in memory bounded whatever the program's
// length: the path as a simplified trace (plot_trace.hpp, thinned first by plot_trace_feed.hpp),
// or one per layer shown for the layers view (plot_layers.hpp), the time series as min/max
// buckets (plot_envelope.hpp), a histogram of the extruded length by speed, the extruded bounding
// box (exact, from every tick), and the places where the speed dips or a limit binds. add() runs
// on every tick: its cost is part of planner_cli's (a few percent, docs/benchmarks.md).

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "plot_envelope.hpp"
#include "plot_layers.hpp"
#include "plot_selection.hpp"
#include "plot_trace.hpp"
#include "plot_trace_feed.hpp"
#include "steadyfeed/io/program.hpp"

namespace steadyfeed::cli {

// A place marked on the path panel, with its tooltip.
struct PlotMark {
  double x = 0, y = 0;  // projected position [mm]
  double depth = 0;     // 1 - speed / requested for a dip; ticks over for a limit [-]
  bool limit = false;   // a tick above the acceleration limit (else a speed dip) [-]
  std::string text;     // tooltip, naming the G-code line(s)
};

// Extruded length per speed, in bins of `width` [mm].
struct SpeedHistogram {
  static constexpr std::size_t bins = 2048;  // the last bin holds every faster tick [count]
  static constexpr double width = 0.25;      // of a bin [mm/s]
  std::array<double, bins> length{};         // extruded length in [k, k + 1) width [mm]
  void add(double speed, double length_mm) {
    const double bin = std::max(speed, 0.0) * (1 / width);
    length[bin >= bins - 1 ? bins - 1 : static_cast<std::size_t>(bin)] += length_mm;
  }
};

class PlotCollector {
 public:
  // `acceleration_limit` [mm/s^2] is the per-tick limit (infinite if none); the acceleration
  // panel clips at clip_factor times it.
  PlotCollector(const PlotSelection& selection, double acceleration_limit);

  static constexpr double clip_factor = 2.2;          // acceleration axis, x the limit [-]
  static constexpr std::size_t trace_points = 60000;  // path budget [count]
  static constexpr std::size_t time_buckets = 4096;   // time series budget [count]
  static constexpr std::size_t max_marks = 150;       // of each kind [count]
  static constexpr double path_width = 860, path_height = 600;  // path panel plot area [px]
  static constexpr double output_tolerance = 0.35;   // chord tolerance of the drawn path [px]
  static constexpr std::size_t layer_budget = 17;    // strided layers of the layers view [count]
  static constexpr std::size_t layer_points = 3000;  // path budget of each of them [count]
  static constexpr double layer_width = 270;         // no panel of the layers view is narrower [px]

  // One tick of the stream.
  void add(const TickRecord& r);
  // After the last tick of a run: its dips and lines for the marks.
  void on_run(const RunStats& stats);
  // Keeps the trace's last point and closes the envelope; call once, after the last tick.
  void finish();

  const PlotSelection& selection() const noexcept { return selection_; }
  const Trace& trace() const noexcept { return trace_; }
  // The layers view's layers (empty in the other views).
  const LayerGallery& gallery() const noexcept { return gallery_; }
  const TimeEnvelope& envelope() const noexcept { return envelope_; }
  const SpeedHistogram& histogram() const noexcept { return histogram_; }
  const std::vector<PlotMark>& marks() const noexcept { return marks_; }
  // Projected bounding box of the selected extrusion ticks [mm]; empty when lo > hi.
  const Eigen::Vector2d& extruded_lo() const noexcept { return lo_; }
  const Eigen::Vector2d& extruded_hi() const noexcept { return hi_; }
  // Lowest and highest z of the selected extrusion ticks [mm].
  double extruded_z_lo() const noexcept { return z_lo_; }
  double extruded_z_hi() const noexcept { return z_hi_; }
  // ... and of every selected tick [mm].
  const Eigen::Vector2d& all_lo() const noexcept { return all_lo_; }
  const Eigen::Vector2d& all_hi() const noexcept { return all_hi_; }
  // Selected ticks, those above the limit and above the clip level [count].
  std::uint64_t ticks() const noexcept { return ticks_; }
  std::uint64_t over_limit() const noexcept { return over_limit_; }
  // Largest |qdd_i| per joint and largest path speed over the selected ticks [mm/s^2], [mm/s].
  std::array<double, 3> peak_acceleration() const;
  double peak_speed() const;
  double peak_extruding_speed() const noexcept { return peak_extruding_v_; }
  // The layer shown (the last one when none is selected) and its z [mm]; layers seen [count].
  long layer() const noexcept { return shown_layer_; }
  double layer_z() const noexcept { return shown_z_; }
  long layers() const noexcept { return layers_.index() + 1; }
  double acceleration_limit() const noexcept { return limit_; }

 private:
  bool selected(const TickRecord& r, long layer) const;
  Eigen::Vector2d project(const Eigen::Vector3d& p) const;
  // |third difference of q_i| / dt^3 [mm/s^3]; 0 until three ticks are behind.
  // (inline: defined and used in plot_collector.cpp only, on every tick)
  inline std::array<double, 3> jerk(const TickRecord& r);
  // The extruded box, peak and histogram of an extrusion tick at (x, y) [mm].
  inline void extrusion_tick(const TickRecord& r, double x, double y);
  // The layers view: the tick at (x, y) [mm] to its layer's trace.
  void layer_tick(const TickRecord& r, long layer, double x, double y, bool extruding, bool gap);
  void add_mark(PlotMark mark);
  // Keeps the deepest max_marks dips and the longest max_marks limit streaks.
  void prune_marks();
  // A tick above the acceleration limit: counted, and marked at the start of a streak.
  void count_over_limit(const TickRecord& r, double x, double y);

  PlotSelection selection_;
  double limit_;
  double over_level_, clip_level_;  // above the limit, above the clip level [mm/s^2]
  bool layers_view_;                // one trace per layer shown, not trace_ [-]
  bool xz_;                         // the path is projected on XZ [-]
  Trace trace_;
  TraceFeed feed_;
  LayerGallery gallery_;
  long gallery_layer_ = -1;  // layer of gallery_'s current trace [-]
  TimeEnvelope envelope_;
  SpeedHistogram histogram_;
  LayerTracker layers_;
  std::vector<PlotMark> marks_;
  double dip_floor_ = -1;            // dips this shallow or shallower are no longer kept [-]
  std::vector<PlotMark> run_marks_;  // limit marks of the current run, lines filled by on_run
  bool has_extruded_ = false;        // lo_ and hi_ hold a point
  Eigen::Vector2d lo_{1, 1}, hi_{0, 0}, all_lo_{1, 1}, all_hi_{0, 0};
  double z_lo_ = 0, z_hi_ = 0;  // z range of the extrusion ticks [mm]
  std::uint64_t ticks_ = 0, over_limit_ = 0;
  bool everything_;              // no selection: every tick is shown
  double peak_extruding_v_ = 0;  // [mm/s]
  double speed_step_ = 1;        // speed change that keeps a trace point [mm/s]
  long shown_layer_ = -1;
  double shown_z_ = 0;
  bool run_selected_ = false;   // a tick of the current run was selected
  bool last_selected_ = false;  // the tick before was selected
  bool over_before_ = false;    // the tick before was above the limit
  std::array<double, 3> q_{};   // joints of the tick before [mm]
  std::array<double, 3> d1_{};  // their first and second differences [mm]
  std::array<double, 3> d2_{};
  std::size_t q_count_ = 0;              // ticks behind d2_, up to 3 [count]
  double last_t_ = 0;                    // [s]
  double jerk_dt_ = 0, jerk_scale_ = 0;  // the tick period and 1 / its cube [s], [1/s^3]
};

}  // namespace steadyfeed::cli
