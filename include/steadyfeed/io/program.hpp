#pragma once
// Program planning: the runs of a G-code file (or one point list) in, one record per servo tick
// out. Each run is built into smoothed paths, stepped from rest to rest and mapped to joint
// setpoints; time is continuous over the whole program. Planning time: allocates and may throw
// steadyfeed::Error. Memory does not grow with the file; with the profile policy it does not grow
// with a run either: a run longer than ProgramSettings::window_vertices is planned through a
// window that moves along it (program_window.cpp), and the other policies hold the run whole.
//
// Example:
//   struct Print : steadyfeed::TickSink {
//     void on_tick(const steadyfeed::TickRecord& r) override { send(r.joints); }
//   } sink;
//   const steadyfeed::Config config = steadyfeed::default_config();
//   steadyfeed::ProgramPlanner planner(steadyfeed::program_settings(config, "part.gcode"),
//                                      steadyfeed::make_machine(config.machine), sink);
//   steadyfeed::GcodeReader reader(steadyfeed::parse_options(config));
//   reader.read(file, "part.gcode", planner);  // runs are stepped as they arrive
//
// Choices:
// - Every extrusion and travel run ramps up from rest and down to rest (trapezoid at
//   planner.acceleration); extrusion cruises at planner.speed, travel at planner.travel_speed.
//   A run split by near-reversals is several paths, each from rest to rest; s keeps counting.
// - A blend whose own max constant speed (max_speed.hpp, corner_speeds) is below
//   min_corner_speed is not blended: the run is split there too, so the tool ramps down to rest
//   exactly on that vertex and up again, and the speed of each piece is chosen without it. Each
//   such stop is warned about with its line and position and counted in RunStats::stops and
//   RunStats::slow_corners.
// - The first record of every path repeats the rest position of the previous record one servo
//   period later (a one-tick dwell), so time advances by exactly one period per record.
// - Retraction and unretraction runs (E only) keep the tool still and move e along a trapezoid
//   at the programmed feed (capped at planner.travel_speed) and planner.acceleration.
// - e follows the path: the smoothed arc length is mapped piecewise linearly to polyline arc
//   length (a blend of size delta at vertex j covers polyline length L_j - delta .. L_j + delta),
//   and the run's per-vertex E is interpolated over polyline arc length. Deposition per mm is
//   then constant on ramps as in cruise.
// - A run whose first point is not where the previous run ended (G28 homing sets the position
//   without motion) is preceded by a straight travel there, with a warning.
// - A run that cannot be built (fewer than two distinct points) is skipped with a warning. A
//   vertex or tick outside the workspace throws Error(workspace) naming the G-code line.
// - A windowed run gives the setpoints of the run planned whole (window_vertices = 0) to within
//   rounding, except where a ramp broke a limit near a hand-over: the acceleration the repair
//   rounds of run_speed_plan.hpp settle on depends on the profile of the round that found the
//   break, which a window sees differently (on the heads of benchy and bp_case, one run in a
//   thousand, by at most 1e-5 mm); every limit holds either way.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/core/interpolator.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/core/stepper.hpp"
#include "steadyfeed/io/config.hpp"
#include "steadyfeed/io/gcode.hpp"
#include "steadyfeed/io/point_list.hpp"
#include "steadyfeed/plan/machine_limits.hpp"
#include "steadyfeed/plan/max_speed.hpp"
#include "steadyfeed/plan/path_builder.hpp"
#include "steadyfeed/plan/path_samples.hpp"
#include "steadyfeed/plan/run_speed_plan.hpp"
#include "steadyfeed/plan/speed_choice.hpp"

namespace steadyfeed {

namespace program_detail {
struct PathStretches;
struct StretchRange;
struct HandOver;
}  // namespace program_detail

// The part of `limits` that `kind` enforces, the rest infinite (see Machine::limits).
MachineLimits enforced_limits(Kinematics kind, const MachineLimits& limits);

// The machine a program is planned for: one of two kinematics, chosen at run time.
struct Machine {
  // Which of the two members is used [-].
  Kinematics kind = Kinematics::delta;
  // Linear delta kinematics (kind == delta).
  LinearDelta delta;
  // Cartesian kinematics (kind == cartesian).
  Cartesian cartesian;
  // The limits planning and the tick check keep: a delta's carriage limits (its tool fields
  // infinite, as Klipper enforces no tool limit there), a Cartesian machine's tool limits (its
  // joint fields infinite).
  MachineLimits limits = enforced_limits(Kinematics::delta, default_machine_limits());

  // Calls f with the kinematics in use, LinearDelta or Cartesian: the one place the kind is
  // read, so that the planning code is one template for both.
  template <typename F>
  decltype(auto) visit(F&& f) const {
    if (kind == Kinematics::delta) return f(delta);
    return f(cartesian);
  }
};

// The speed limit of the per-tick check [mm/s]: each carriage's |qd| on a delta, the tool's |v|
// on a Cartesian machine.
double tick_speed_limit(const Machine& machine);
// The acceleration limit of the per-tick check [mm/s^2]: each carriage's |qdd| on a delta, the
// tool's |a| on a Cartesian machine; also the cap on M204 accelerations.
double tick_acceleration_limit(const Machine& machine);

// The planner settings of a validated configuration (Config::planner) with `file_name`, which
// names the input in messages.
ProgramSettings program_settings(const Config& config, const std::string& file_name);
// The G-code reader settings of a configuration (Config::gcode) with where G28 homes the
// machine.
ParseOptions parse_options(const Config& config);
// The machine of a configuration; throws Error(config) for an impossible delta geometry.
Machine make_machine(const MachineConfig& config);

// One servo tick of the program: the record that is streamed.
struct TickRecord {
  double t = 0;                                        // time since program start [s]
  double s = 0;                                        // arc length within the run [mm]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // tool position [mm]
  double speed = 0;                                    // path speed [mm/s]
  double requested_speed = 0;  // feed asked for here, before the limits (0 at rest) [mm/s]
  Eigen::Vector3d joints = Eigen::Vector3d::Zero();              // joint setpoints q [mm]
  double e = 0;                                                  // extruder position [mm]
  double e_rate = 0;                                             // de/dt [mm/s]
  std::uint64_t run = 0;                                         // run index from 0 [-]
  Eigen::Vector3d joint_velocity = Eigen::Vector3d::Zero();      // qd [mm/s]
  Eigen::Vector3d joint_acceleration = Eigen::Vector3d::Zero();  // qdd [mm/s^2]
  RunKind kind = RunKind::travel;                                // what the run does [-]
};

// A place where the profile policy runs below the requested feed because a limit needs it.
struct SpeedDip {
  std::size_t line = 0;  // G-code line of the corner or move there (1-based, 0 unknown)
  double speed = 0;      // the speed the limits allow there [mm/s]
  double requested = 0;  // the feed asked for [mm/s]
  std::string limit;     // LimitKind that binds, as spelled in the enum
  int joint = -1;        // joint of a joint limit, -1 for tool limits [-]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // where it binds [mm]
};

// What planning and stepping one run gave.
struct RunStats {
  std::uint64_t index = 0;         // run index, as in TickRecord::run [-]
  RunKind kind = RunKind::travel;  // what the extruder does
  bool inserted = false;           // a travel the planner added to close a position gap
  std::size_t first_line = 0;      // source line of the first move (1-based, 0 unknown)
  std::size_t last_line = 0;       // source line of the last move
  std::size_t vertices = 0;        // polyline vertices [count]
  std::size_t paths = 0;           // rest-to-rest paths (split at exact stops) [count]
  double polyline_length = 0;      // XYZ polyline length [mm]
  double length = 0;               // smoothed path length (|delta e| for E-only runs) [mm]
  double speed = 0;                // highest speed asked for (feed) [mm/s]
  double speed_used = 0;           // lowest cruise speed used over the run's paths [mm/s]
  double at_feed_length = 0;       // path length run at its requested feed [mm]
  // Profile policy: where a limit lowered the speed, one dip per stretch of the run held below
  // its feed, at its lowest. At most max_dips are kept, the deepest (1 - speed / requested), in
  // path order, so that a run of any length keeps a bounded record; dip_count counts them all.
  static constexpr std::size_t max_dips = 1000;  // [count]
  std::vector<SpeedDip> dips;
  std::uint64_t dip_count = 0;     // dips of the run, kept or not [count]
  double peak_speed = 0;           // highest path speed reached [mm/s]
  double start_time = 0;           // time of the first record [s]
  double duration = 0;             // time from first to last record [s]
  std::uint64_t ticks = 0;         // records streamed [count]
  double ripple = 0;               // max |ds/(v Ts) - 1| over cruise ticks [-]
  std::uint64_t cruise_ticks = 0;  // ticks the ripple was measured over [count]
  double max_deviation = 0;        // largest corner deviation from its vertex [mm]
  std::size_t blended = 0;         // corners blended [count]
  std::size_t capped = 0;          // blends shrunk by the edge cap [count]
  std::size_t stops = 0;           // exact stops: near-reversals and slow corners [count]
  Eigen::Vector3d peak_joint_velocity = Eigen::Vector3d::Zero();      // max |qd_i| [mm/s]
  Eigen::Vector3d peak_joint_acceleration = Eigen::Vector3d::Zero();  // max |qdd_i| [mm/s^2]
  // Largest third difference of each joint's positions over four setpoints joined by three
  // cruise tick pairs, |q_k - 3 q_k-1 + 3 q_k-2 - q_k-3| / Ts^3 [mm/s^3]: cruise ticks only, as
  // the trapezoid's own acceleration steps where its ramps meet the cruise by design; on a
  // Cartesian machine the joints are x, y, z.
  Eigen::Vector3d peak_joint_jerk = Eigen::Vector3d::Zero();
  double peak_velocity_time = 0;           // time of the largest |qd| [s]
  double peak_acceleration_time = 0;       // time of the largest |qdd| [s]
  std::uint64_t limit_exceeded_ticks = 0;  // ticks above a joint limit [count]
  // Feasibility scan (max_speed.hpp), the path with the lowest max constant speed:
  bool scanned = false;           // a scan was made [-]
  double max_feasible_speed = 0;  // largest feasible constant speed [mm/s]
  std::string binding_limit;      // LimitKind that binds it, as spelled in the enum
  int binding_joint = -1;         // joint of a joint limit, -1 for tool limits [-]
  std::size_t binding_line = 0;   // source line of the polyline edge or corner there
  Eigen::Vector3d binding_position = Eigen::Vector3d::Zero();  // where it binds [mm]
  bool feasible = true;          // every path's speed keeps the scanned limits [-]
  bool lowered = false;          // max_feasible lowered the speed of a path [-]
  std::size_t slow_corners = 0;  // blends below min_corner_speed, made exact stops [count]
};

// Program totals.
struct ProgramTotals {
  std::uint64_t runs = 0;                  // runs stepped, inserted travels included [count]
  std::uint64_t skipped_runs = 0;          // runs that could not be built [count]
  std::uint64_t ticks = 0;                 // records streamed [count]
  double length = 0;                       // smoothed XYZ path length [mm]
  double extrusion_length = 0;             // smoothed XYZ length of extrusion runs [mm]
  double extrusion_at_feed_length = 0;     // ... of it run at the requested feed [mm]
  std::uint64_t dips = 0;                  // SpeedDip records over all runs [count]
  // Corner blends the edge cap made smaller than the tolerance or delta asked (RunStats::capped
  // summed): routine on slicer files, whose edges are often shorter than a blend, and not a
  // warning, since a smaller blend deviates less from the vertex [count].
  std::uint64_t capped_blends = 0;
  double duration = 0;                     // time of the last record [s]
  std::uint64_t warnings = 0;              // warnings issued, parser warnings included [count]
  std::uint64_t limit_exceeded_ticks = 0;  // ticks above a joint limit [count]
};

// Receives the planner's output. on_tick is called once per servo tick, in time order.
class TickSink {
 public:
  virtual ~TickSink() = default;
  // One record; the reference is only valid during the call.
  virtual void on_tick(const TickRecord& record) = 0;
  // After the last record of a run.
  virtual void on_run(const RunStats& stats) { (void)stats; }
  // A warning of the planner or, forwarded, of the G-code reader (one type for both).
  virtual void on_warning(const Warning& warning) { (void)warning; }
};

// Plans and steps runs as they arrive. It is a RunSink, so GcodeReader can feed it directly.
class ProgramPlanner final : public RunSink {
 public:
  // Throws Error(config) for invalid motion settings. `sink` must outlive the planner.
  ProgramPlanner(ProgramSettings settings, const Machine& machine, TickSink& sink);
  ~ProgramPlanner() override;
  ProgramPlanner(const ProgramPlanner&) = delete;
  ProgramPlanner& operator=(const ProgramPlanner&) = delete;

  // Plans and streams one run (RunSink). Throws Error(workspace / input / infeasible). A run
  // passed in pieces (Run::continues, ParseOptions::run_chunk_vertices) is planned as one run;
  // with the profile policy, a run longer than ProgramSettings::window_vertices is planned
  // through a moving window, and its setpoints leave while later pieces are still to come.
  void on_run(Run&& run) override;
  // Forwards a reader warning to the sink.
  void on_warning(const Warning& warning) override;

  // Plans a point list as one extrusion run with e = 0 (lines are point-list lines).
  void plan_points(const std::vector<ListedPoint>& points);
  // The same for a list handed over in pieces (read_point_list() with a piece size), `more`
  // true on every piece but the last: setpoints leave as the pieces come.
  void plan_points(const std::vector<ListedPoint>& points, bool more);

  // Totals so far.
  const ProgramTotals& totals() const noexcept { return totals_; }
  // The settings in use.
  const ProgramSettings& settings() const noexcept { return settings_; }

 private:
  struct PathMap;
  struct PlannedPath;
  // The per-tick check's bounds with their rounding slack, computed once per path.
  struct TickLimits {
    double speed;         // tick_speed_limit(), a little above [mm/s]
    double acceleration;  // tick_acceleration_limit(), a little above [mm/s^2]
  };
  struct RunPolyline;
  struct Window;
  struct OpenRun;
  // Local ticks of a path's stepper that are streamed, [first, last]: a window handed over
  // from the previous one computes its ticks up to `first` without streaming them. (Not a
  // default argument inside this class: clang needs the initializers complete there.)
  struct TickRange {
    std::int64_t first = 0;
    std::int64_t last = std::numeric_limits<std::int64_t>::max();
  };
  void warn(std::size_t line, std::string message);
  RunVertex listed_vertex(const ListedPoint& p) const;
  // Runs of this kind go through the window when they are long (profile policy, a window set).
  bool plans_in_windows(RunKind kind) const;
  // Builds the paths of a run's polyline split at the run vertices `stops` (sorted, inner), each
  // piece from rest to rest; returns the diagnostics summed over the pieces. Throws as
  // build_paths().
  static PathDiagnostics build_pieces(const std::vector<Eigen::Vector3d>& points,
                                      const std::vector<std::size_t>& stops,
                                      const PathSettings& settings, std::vector<PlannedPath>& out);
  // Plans and streams one run on the machine's kinematics (one dispatch, Machine::visit).
  void plan_motion(const Run& run, bool inserted);
  template <typename K>
  void plan_run(const K& kinematics, const Run& run, bool inserted);
  // The run's points with their polyline length and E; throws Error(workspace) naming the
  // first point outside the workspace.
  template <typename K>
  RunPolyline run_polyline(const K& kinematics, const Run& run) const;
  // fixed and max_feasible: splits the run at corners slower than planner.min_corner_speed
  // until none is left; returns those run vertices, ascending, their speeds in `slow`.
  template <typename K>
  std::vector<std::size_t> stop_at_slow_corners(const K& kinematics, const RunPolyline& line,
                                                const MotionSettings& motion, const Run& run,
                                                std::vector<PlannedPath>& paths,
                                                PathDiagnostics& diagnostics,
                                                std::vector<CornerSpeed>& slow);
  // A run's stats before any path is stepped: counts, lengths and the start time.
  RunStats start_stats(const Run& run, bool inserted, const RunPolyline& line, std::size_t paths,
                       const PathDiagnostics& diagnostics, std::size_t floor_stops);
  // One warning per corner made an exact stop, in vertex order (sorts `slow`).
  void warn_slow_corners(const Run& run, std::vector<CornerSpeed>& slow);
  // The map from a path's arc length to the run's polyline length and E.
  static PathMap path_map(const PlannedPath& p, const RunPolyline& line);
  // Chooses the speed of one path (profile or one speed) and steps it.
  template <typename K>
  void plan_and_step_path(const K& kinematics, const PlannedPath& p, const RunPolyline& line,
                          const MotionSettings& motion, const Run& run, double s_offset,
                          RunStats& stats);
  // Totals, warnings and the sink's on_run() once every path of a run is stepped.
  void finish_run(const Run& run, const PathDiagnostics& diagnostics, double length,
                  RunStats& stats);
  void plan_extruder(const Run& run);
  MachineLimits scan_limits() const;
  // choose_speed() for one path; appends the own speeds of its slow corners to `slow` (vertex
  // shifted by `offset` to a run vertex).
  template <typename K>
  SpeedChoice scan_path(const K& kinematics, const Path& path, std::size_t offset,
                        const MotionSettings& motion, const Run& run,
                        std::vector<CornerSpeed>& slow);
  // Checks a constant-speed choice against the trapezoid actually stepped, ramps included:
  // fixed reports whether it holds; max_feasible lowers the speed (and, when the ramp alone
  // breaks a limit, the ramp acceleration) until it does.
  template <typename K>
  void confirm_with_ramps(const K& kinematics, const Path& path, const MachineLimits& limits,
                          const ScanSettings& sampling, double requested,
                          SpeedChoice& choice) const;
  // Records a path's speed choice in the stats, reports an infeasible speed; returns the speed.
  template <typename K>
  double apply_choice(const SpeedChoice& choice, PathMap& map, const Run& run, RunStats& stats);
  // The requested feed of the move ending at run vertex v [mm/s].
  double requested_feed(const Run& run, std::size_t v) const;
  // The tangential acceleration of the move ending at run vertex v [mm/s^2].
  double requested_acceleration(const Run& run, std::size_t v) const;
  // The profile policy's plan of one path; adds its dips to `stats`.
  template <typename K>
  RunSpeedPlan plan_profile_path(const K& kinematics, const Path& path, std::size_t offset,
                                 PathMap& map, const Run& run, RunStats& stats);
  // The profile policy's plan of one path and its stretches, nothing recorded yet.
  template <typename K>
  RunSpeedPlan profile_plan(const K& kinematics, const Path& path, std::size_t offset, PathMap& map,
                            const Run& run, program_detail::PathStretches& stretches) const;
  // Steps a path along the trapezoid of `motion` or, when `plan` is given, its profile; streams
  // the ticks of `range`.
  template <typename K>
  void step_path(const K& kinematics, const Path& path, const MotionSettings& motion,
                 const RunSpeedPlan* plan, PathMap& map, const Run& run, double s_offset,
                 RunStats& stats, TickRange range);
  // Long runs through a moving window (program_window.cpp).
  void open_run(Run&& run, bool inserted);
  void continue_run(Run&& run);
  template <typename K>
  void take_piece(const K& kinematics, const Run& run, bool final);
  template <typename K>
  void advance_window(const K& kinematics, bool final);
  template <typename K>
  bool start_window(const K& kinematics, std::size_t last, bool final);
  template <typename K>
  void stream_to_last_stop(const K& kinematics, Window& w, bool all);
  template <typename K>
  bool next_window(const K& kinematics, std::size_t held_last, bool final);
  template <typename K>
  bool grow_window(const K& kinematics, std::size_t held_last);
  template <typename K>
  std::unique_ptr<Window> plan_window(const K& kinematics, std::size_t first,
                                      std::size_t last) const;
  template <typename K>
  void hand_over(const K& kinematics, const program_detail::HandOver& h, Window& next);
  template <typename K>
  void step_window_path(const K& kinematics, Window& w, std::size_t i, TickRange range,
                        program_detail::StretchRange stretches, std::size_t vertex_end);
  void close_run();
  static std::size_t end_overlap(const Window& w);
  // Peaks and the per-tick limit check of one setpoint; `line` names it in a --strict error.
  template <typename K>
  void check_tick_limits(const TickOutput& out, const TickLimits& limits,
                         const MotionSettings& motion, const Run& run, std::size_t line,
                         RunStats& stats);
  void emit(TickRecord& record);

  ProgramSettings settings_;
  Machine machine_;
  TickSink* sink_;
  ProgramTotals totals_;
  std::uint64_t next_tick_ = 0;  // global index of the next record
  std::uint64_t next_run_ = 0;   // index of the next run
  bool started_ = false;         // a record has been streamed
  Eigen::Vector3d last_position_ = Eigen::Vector3d::Zero();
  double last_e_ = 0;
  std::unique_ptr<OpenRun> open_;  // the run being planned window by window, if any
  // A point list coming in pieces: skipped runs before it, points so far [count].
  struct ListedPieces {
    std::uint64_t skipped = 0;
    std::size_t points = 0;
  } listed_;
};

}  // namespace steadyfeed
