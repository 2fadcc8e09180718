#include "steadyfeed/io/program.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <utility>

#include "program_parts.hpp"
#include "steadyfeed/core/interpolator.hpp"
#include "steadyfeed/io/machine_setup.hpp"
#include "steadyfeed/plan/checks.hpp"
#include "steadyfeed/plan/error.hpp"
#include "steadyfeed/plan/polyline_split.hpp"

namespace steadyfeed {

using program_detail::outside_text;
using program_detail::path_stretches;
using program_detail::PathStretches;
using program_detail::point_text;
using program_detail::record_dips;
using program_detail::record_lowest_binding;
using program_detail::require_reachable;

ProgramSettings program_settings(const Config& config, const std::string& file_name) {
  ProgramSettings settings = config.planner;
  settings.file_name = file_name;
  return settings;
}

ParseOptions parse_options(const Config& config) {
  ParseOptions options = config.gcode;
  options.home_position = home_position(config.machine);
  options.home_all_axes = homes_all_axes(config.machine);
  if (config.planner.speed_policy == SpeedPolicy::profile)
    options.run_chunk_vertices = config.planner.window_vertices;
  return options;
}

MachineLimits enforced_limits(Kinematics kind, const MachineLimits& limits) {
  MachineLimits enforced;  // every field infinite: no limit
  if (kind == Kinematics::delta) {
    enforced.max_joint_velocity = limits.max_joint_velocity;
    enforced.max_joint_acceleration = limits.max_joint_acceleration;
  } else {
    enforced.max_speed = limits.max_speed;
    enforced.max_acceleration = limits.max_acceleration;
  }
  return enforced;
}

double tick_speed_limit(const Machine& machine) {
  return machine.kind == Kinematics::delta ? machine.limits.max_joint_velocity
                                           : machine.limits.max_speed;
}

double tick_acceleration_limit(const Machine& machine) {
  return machine.kind == Kinematics::delta ? machine.limits.max_joint_acceleration
                                           : machine.limits.max_acceleration;
}

Machine make_machine(const MachineConfig& config) {
  Machine machine;
  machine.kind = config.kinematics;
  if (config.kinematics == Kinematics::delta)
    machine.delta = make_linear_delta(delta_geometry(config));
  else
    machine.cartesian = cartesian_axes(config);
  machine.limits = enforced_limits(config.kinematics, config.limits);
  return machine;
}

void ProgramPlanner::warn(std::size_t line, std::string message) {
  ++totals_.warnings;
  sink_->on_warning({line, std::move(message)});
}

void ProgramPlanner::on_warning(const Warning& warning) {
  warn(warning.line, warning.message);
}

void ProgramPlanner::emit(TickRecord& record) {
  record.t = static_cast<double>(next_tick_) * settings_.motion.servo_period;
  ++next_tick_;
  ++totals_.ticks;
  totals_.duration = record.t;
  started_ = true;
  last_position_ = record.position;
  last_e_ = record.e;
  sink_->on_tick(record);
}

void ProgramPlanner::on_run(Run&& run) {
  if (open_) return continue_run(std::move(run));
  if (run.vertices.empty()) return;
  const RunVertex& first = run.vertices.front();
  if (started_ && (first.position - last_position_).norm() > settings_.gap_distance) {
    Run gap;
    gap.kind = RunKind::travel;
    RunVertex from = first;
    from.position = last_position_;
    from.e = last_e_;
    gap.vertices = {from, first};
    warn(first.line, "the run starting here does not start where the tool is (" +
                         point_text(last_position_) + " -> " + point_text(first.position) +
                         "); inserted a straight travel");
    plan_motion(gap, true);
  }
  if (run.continues ||
      (plans_in_windows(run.kind) && run.vertices.size() > settings_.window_vertices))
    open_run(std::move(run), false);
  else if (run.kind == RunKind::retraction || run.kind == RunKind::unretraction)
    plan_extruder(run);
  else
    plan_motion(run, false);
}

bool ProgramPlanner::plans_in_windows(RunKind kind) const {
  return settings_.speed_policy == SpeedPolicy::profile && settings_.window_vertices > 0 &&
         (kind == RunKind::extrusion || kind == RunKind::travel);
}

RunVertex ProgramPlanner::listed_vertex(const ListedPoint& p) const {
  RunVertex v;
  v.position = p.position;
  v.line = p.line;
  v.feed = settings_.motion.speed;
  v.feed_given = true;
  return v;
}

void ProgramPlanner::plan_points(const std::vector<ListedPoint>& points) {
  const std::size_t window = settings_.window_vertices;
  if (plans_in_windows(RunKind::extrusion) && points.size() > window) {
    // In pieces of one window, as planner_cli reads a list.
    for (std::size_t from = 0; from < points.size(); from += window) {
      const std::size_t to = std::min(from + window, points.size());
      plan_points({points.begin() + static_cast<std::ptrdiff_t>(from),
                   points.begin() + static_cast<std::ptrdiff_t>(to)},
                  to < points.size());
    }
    return;
  }
  Run run;
  run.kind = RunKind::extrusion;
  for (const ListedPoint& p : points) run.vertices.push_back(listed_vertex(p));
  const std::uint64_t skipped = totals_.skipped_runs;
  if (!run.vertices.empty()) plan_motion(run, false);
  if (run.vertices.empty() || totals_.skipped_runs != skipped)
    throw Error(ErrorKind::input,
                "a point list needs at least two distinct points, got " +
                    std::to_string(points.size()) + " points",
                SourceLocation{settings_.file_name, 0, 0, ""});
}

// Builds the paths of a run's polyline split at the run vertices `stops` (sorted, inner), each
// piece from rest to rest; returns the diagnostics summed over the pieces. Per-vertex blend
// overrides keep naming run vertices. Throws as build_paths().
PathDiagnostics ProgramPlanner::build_pieces(const std::vector<Eigen::Vector3d>& points,
                                             const std::vector<std::size_t>& stops,
                                             const PathSettings& settings,
                                             std::vector<PlannedPath>& out) {
  out.clear();
  PathDiagnostics total;
  const std::vector<std::vector<Eigen::Vector3d>> pieces = split_at_vertices(points, stops);
  std::size_t offset = 0;
  for (const std::vector<Eigen::Vector3d>& piece : pieces) {
    PathSettings local = settings;
    local.overrides.clear();
    for (const BlendOverride& o : settings.overrides) {
      if (o.vertex >= offset && o.vertex < offset + piece.size())
        local.overrides.push_back({o.vertex - offset, o.blend});
      else if (o.vertex >= points.size())
        local.overrides.push_back(o);  // let build_paths() report it
    }
    PathSet set = build_paths(piece, local);
    const PathDiagnostics& d = set.diagnostics;
    total.input_points += d.input_points;
    total.merged_points += d.merged_points;
    total.blended += d.blended;
    total.collinear += d.collinear;
    total.stops += d.stops;
    total.capped += d.capped;
    total.max_deviation = std::max(total.max_deviation, d.max_deviation);
    total.max_curvature = std::max(total.max_curvature, d.max_curvature);
    std::size_t first = offset;
    for (Path& path : set.runs) {
      PlannedPath planned;
      planned.offset = offset;
      planned.first = first;
      planned.last = offset + piece.size() - 1;
      if (!path.corners().empty() && path.corners().back().kind == CornerKind::stop)
        planned.last = offset + path.corners().back().vertex;
      first = planned.last;
      planned.path = std::move(path);
      out.push_back(std::move(planned));
    }
    offset += piece.size() - 1;
  }
  return total;
}

MachineLimits ProgramPlanner::scan_limits() const {
  return machine_.limits;
}

void ProgramPlanner::plan_motion(const Run& run, bool inserted) {
  machine_.visit([&](const auto& kinematics) { plan_run(kinematics, run, inserted); });
}

template <typename K>
void ProgramPlanner::plan_run(const K& kinematics, const Run& run, bool inserted) {
  const RunPolyline line = run_polyline(kinematics, run);
  std::vector<PlannedPath> paths;
  PathDiagnostics diagnostics;
  try {
    diagnostics = build_pieces(line.points, {}, settings_.path, paths);
  } catch (const Error& error) {
    if (error.kind() != ErrorKind::input) throw;
    ++totals_.skipped_runs;
    warn(run.vertices.front().line, std::string("skipped a ") + to_string(run.kind) +
                                        " run that cannot be built: " + error.message());
    return;
  }
  const bool profiled = settings_.speed_policy == SpeedPolicy::profile;
  const std::size_t n = run.vertices.size();
  // One speed per run: the lowest feed the run asks for, so that no move runs faster than asked.
  double speed = std::numeric_limits<double>::infinity(), highest = 0;
  for (std::size_t v = 1; v < n; ++v) {
    speed = std::min(speed, requested_feed(run, v));
    highest = std::max(highest, requested_feed(run, v));
  }
  MotionSettings motion = settings_.motion;
  motion.speed = speed;
  motion.acceleration = requested_acceleration(run, n - 1);

  std::vector<CornerSpeed> slow;  // own speeds of the corners made exact stops
  std::vector<std::size_t> floor_stops;
  if (settings_.feasibility_scan && !profiled)
    floor_stops = stop_at_slow_corners(kinematics, line, motion, run, paths, diagnostics, slow);

  RunStats stats = start_stats(run, inserted, line, paths.size(), diagnostics, floor_stops.size());
  stats.speed = profiled ? highest : speed;
  warn_slow_corners(run, slow);

  double s_offset = 0;
  for (const PlannedPath& p : paths) {
    plan_and_step_path(kinematics, p, line, motion, run, s_offset, stats);
    s_offset += p.path.length();
  }
  finish_run(run, diagnostics, s_offset, stats);
}

template <typename K>
ProgramPlanner::RunPolyline ProgramPlanner::run_polyline(const K& kinematics,
                                                         const Run& run) const {
  const std::size_t n = run.vertices.size();
  RunPolyline line;
  line.points.resize(n);
  line.length.assign(n, 0.0);
  line.e.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const RunVertex& v = run.vertices[i];
    require_reachable(kinematics, v, settings_.file_name);
    line.points[i] = v.position;
    line.e[i] = v.e;
    if (i > 0) line.length[i] = line.length[i - 1] + (line.points[i] - line.points[i - 1]).norm();
  }
  return line;
}

// Corners too slow for any useful constant speed become exact stops: the polyline is split
// there and the speed is chosen again on the pieces, which no longer hold those corners.
// Splitting leaves the other blends as they were, so this normally takes one rebuild; each
// round adds at least one inner vertex, so it ends.
template <typename K>
std::vector<std::size_t> ProgramPlanner::stop_at_slow_corners(
    const K& kinematics, const RunPolyline& line, const MotionSettings& motion, const Run& run,
    std::vector<PlannedPath>& paths, PathDiagnostics& diagnostics, std::vector<CornerSpeed>& slow) {
  std::vector<std::size_t> floor_stops;  // run vertices made exact stops, ascending
  for (;;) {
    std::vector<std::size_t> found;
    for (PlannedPath& p : paths) {
      p.choice = scan_path(kinematics, p.path, p.offset, motion, run, slow);
      for (std::size_t v : p.choice.stop_vertices) found.push_back(p.offset + v);
    }
    if (found.empty()) return floor_stops;
    floor_stops.insert(floor_stops.end(), found.begin(), found.end());
    std::sort(floor_stops.begin(), floor_stops.end());
    floor_stops.erase(std::unique(floor_stops.begin(), floor_stops.end()), floor_stops.end());
    diagnostics = build_pieces(line.points, floor_stops, settings_.path, paths);
  }
}

RunStats ProgramPlanner::start_stats(const Run& run, bool inserted, const RunPolyline& line,
                                     std::size_t paths, const PathDiagnostics& diagnostics,
                                     std::size_t floor_stops) {
  const std::size_t n = run.vertices.size();
  RunStats stats;
  stats.index = next_run_++;
  stats.kind = run.kind;
  stats.inserted = inserted;
  stats.first_line = n > 1 ? run.vertices[1].line : run.vertices.front().line;
  stats.last_line = run.vertices.back().line;
  stats.vertices = n;
  stats.paths = paths;
  stats.polyline_length = line.length.back();
  stats.max_deviation = diagnostics.max_deviation;
  stats.blended = diagnostics.blended;
  stats.capped = diagnostics.capped;
  stats.stops = diagnostics.stops + floor_stops;
  stats.slow_corners = floor_stops;
  stats.start_time = static_cast<double>(next_tick_) * settings_.motion.servo_period;
  return stats;
}

void ProgramPlanner::warn_slow_corners(const Run& run, std::vector<CornerSpeed>& slow) {
  std::sort(slow.begin(), slow.end(),
            [](const CornerSpeed& a, const CornerSpeed& b) { return a.vertex < b.vertex; });
  for (const CornerSpeed& c : slow) {
    const RunVertex& v = run.vertices[c.vertex];
    char text[320];
    std::snprintf(text, sizeof text,
                  "corner at %s allows only %.6g mm/s by itself (bound by %s), below "
                  "planner.min_corner_speed = %g mm/s; it became an exact stop",
                  point_text(v.position).c_str(), c.max.speed, to_string(c.max.binding),
                  settings_.min_corner_speed);
    warn(v.line, text);
  }
}

// The map from a path's arc length to the run's polyline: the polyline length at each blend's
// ends is the vertex's less or plus the blend's delta, linear in between.
ProgramPlanner::PathMap ProgramPlanner::path_map(const PlannedPath& p, const RunPolyline& line) {
  const Path& path = p.path;
  PathMap map;
  map.poly_l = &line.length;
  map.poly_e = &line.e;
  const double start_l = line.length[p.first];
  const double end_l = std::max(line.length[p.last], start_l);
  map.knot_s.push_back(0);
  map.knot_l.push_back(start_l);
  for (const Segment<double>& seg : path.segments()) {
    if (seg.corner < 0) continue;
    const CornerReport& c = path.corners()[static_cast<std::size_t>(seg.corner)];
    const double l = line.length[p.offset + c.vertex];
    map.knot_s.push_back(seg.start);
    map.knot_l.push_back(std::max(l - c.delta, map.knot_l.back()));
    map.knot_s.push_back(seg.start + seg.length);
    map.knot_l.push_back(std::max(l + c.delta, map.knot_l.back()));
  }
  map.knot_s.push_back(path.length());
  map.knot_l.push_back(std::max(end_l, map.knot_l.back()));
  // The edge cursor starts on the edge ending at the path's first vertex, so that a path
  // starting at a stop takes that vertex's E, as one built from the start would.
  map.first_edge = p.first > 0 ? p.first - 1 : 0;
  map.rewind();
  return map;
}

template <typename K>
void ProgramPlanner::plan_and_step_path(const K& kinematics, const PlannedPath& p,
                                        const RunPolyline& line, const MotionSettings& motion,
                                        const Run& run, double s_offset, RunStats& stats) {
  const bool profiled = settings_.speed_policy == SpeedPolicy::profile;
  PathMap map = path_map(p, line);
  MotionSettings path_motion = motion;
  RunSpeedPlan plan;
  if (profiled) {
    plan = plan_profile_path(kinematics, p.path, p.offset, map, run, stats);
    path_motion.speed = std::numeric_limits<double>::infinity();
    for (const SpeedStretch& st : plan.stretches)
      path_motion.speed = std::min(path_motion.speed, st.cap);
  } else if (settings_.feasibility_scan) {
    const double chosen = apply_choice<K>(p.choice, map, run, stats);
    if (chosen > 0) path_motion.speed = chosen;
    if (p.choice.acceleration > 0) path_motion.acceleration = p.choice.acceleration;
  }
  map.rewind();
  step_path(kinematics, p.path, path_motion, profiled ? &plan : nullptr, map, run, s_offset, stats,
            TickRange{});
  stats.speed_used =
      stats.speed_used > 0 ? std::min(stats.speed_used, path_motion.speed) : path_motion.speed;
}

void ProgramPlanner::finish_run(const Run& run, const PathDiagnostics& diagnostics, double length,
                                RunStats& stats) {
  stats.length = length;
  stats.duration = totals_.duration - stats.start_time;
  totals_.length += stats.length;
  program_detail::keep_deepest_dips(stats.dips, RunStats::max_dips, false);
  totals_.dips += stats.dip_count;
  totals_.capped_blends += stats.capped;
  if (run.kind == RunKind::extrusion) {
    totals_.extrusion_length += stats.length;
    totals_.extrusion_at_feed_length += stats.at_feed_length;
  }
  ++totals_.runs;

  if (diagnostics.stops > 0)
    warn(stats.first_line, std::to_string(diagnostics.stops) + " near-reversal(s) in this " +
                               to_string(run.kind) + " run became exact stops");
  if (stats.limit_exceeded_ticks > 0) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "%s run (lines %zu-%zu) exceeds a joint limit on %llu ticks: peak |qd| %.6g "
                  "mm/s (limit %g), peak |qdd| %.6g mm/s^2 (limit %g)",
                  to_string(run.kind), stats.first_line, stats.last_line,
                  static_cast<unsigned long long>(stats.limit_exceeded_ticks),
                  stats.peak_joint_velocity.maxCoeff(), tick_speed_limit(machine_),
                  stats.peak_joint_acceleration.maxCoeff(), tick_acceleration_limit(machine_));
    warn(stats.first_line, text);
  }
  sink_->on_run(stats);
}

double ProgramPlanner::requested_feed(const Run& run, std::size_t v) const {
  const RunVertex& x = run.vertices[v];
  if (run.kind == RunKind::extrusion && settings_.speed_overrides_feed)
    return settings_.motion.speed;
  if (!x.feed_given && run.kind != RunKind::extrusion) return settings_.travel_speed;
  return x.feed;
}

double ProgramPlanner::requested_acceleration(const Run& run, std::size_t v) const {
  const double asked = run.vertices[v].acceleration;
  return std::min(asked > 0 ? asked : settings_.motion.acceleration,
                  tick_acceleration_limit(machine_));
}

template <typename K>
RunSpeedPlan ProgramPlanner::plan_profile_path(const K& kinematics, const Path& path,
                                               std::size_t offset, PathMap& map, const Run& run,
                                               RunStats& stats) {
  PathStretches stretches;
  RunSpeedPlan plan = profile_plan(kinematics, path, offset, map, run, stretches);
  record_lowest_binding(plan, stretches, run, stats);
  bool capped_before = false;
  record_dips(plan, stretches, run, stats, {}, capped_before);
  return plan;
}

template <typename K>
RunSpeedPlan ProgramPlanner::profile_plan(const K& kinematics, const Path& path, std::size_t offset,
                                          PathMap& map, const Run& run,
                                          PathStretches& stretches) const {
  stretches = path_stretches(
      path, offset, map, [&](std::size_t v) { return requested_feed(run, v); },
      [&](std::size_t v) { return requested_acceleration(run, v); },
      settings_.max_jerk.value_or(0.0));
  ScanSettings scan;
  scan.servo_period = settings_.motion.servo_period;
  RunSpeedPlan plan;
  try {
    plan = plan_run_speed(path, kinematics, scan_limits(), stretches.stretches, stretches.begin,
                          settings_.motion.servo_period, scan);
  } catch (Error& error) {
    if (error.kind() != ErrorKind::workspace && error.kind() != ErrorKind::infeasible) throw;
    throw Error(
        error.kind(),
        (error.kind() == ErrorKind::workspace ? "the smoothed path leaves the workspace: " : "") +
            error.message(),
        SourceLocation{settings_.file_name, run.vertices.back().line, 0, ""});
  }
  return plan;
}

template <typename K>
void ProgramPlanner::confirm_with_ramps(const K& kinematics, const Path& path,
                                        const MachineLimits& limits, const ScanSettings& sampling,
                                        double requested, SpeedChoice& choice) const {
  const double ts = settings_.motion.servo_period;
  const std::vector<PathSample> samples = path_samples(path, kinematics, sampling);
  const auto holds = [&](double speed, double acceleration) {
    const MotionSettings motion{speed, acceleration, ts};
    return trapezoid_holds(path, kinematics, samples, motion, limits);
  };
  if (settings_.speed_policy != SpeedPolicy::max_feasible) {
    choice.feasible = choice.speed > 0 && holds(choice.speed, choice.acceleration);
    return;
  }
  // The ramp alone breaks a limit at every speed: a gentler ramp.
  for (int k = 0; k < 30 && !(choice.max.speed > 0); ++k) {
    choice.acceleration /= 2;
    choice.max = max_constant_speed(path, kinematics, limits, choice.acceleration, sampling);
    choice.speed = std::min(requested, choice.max.speed);
  }
  choice.feasible = choice.speed > 0;
  if (!choice.feasible || holds(choice.speed, choice.acceleration)) return;
  // A corner inside a ramp the bound assumed elsewhere: the highest speed the stepped trapezoid
  // itself keeps every limit at, by bisection.
  double lo = 0, hi = choice.speed;
  for (int k = 0; k < 24; ++k) {
    const double mid = (lo + hi) / 2;
    (holds(mid, choice.acceleration) ? lo : hi) = mid;
  }
  choice.speed = choice.max.speed = lo;
  choice.lowered = true;
}

template <typename K>
SpeedChoice ProgramPlanner::scan_path(const K& kinematics, const Path& path, std::size_t offset,
                                      const MotionSettings& motion, const Run& run,
                                      std::vector<CornerSpeed>& slow) {
  const MachineLimits limits = scan_limits();
  ScanSettings scan;
  scan.servo_period = motion.servo_period;
  try {
    SpeedChoice choice = choose_speed(path, kinematics, limits, motion.speed, motion.acceleration,
                                      settings_.speed_policy, settings_.min_corner_speed, scan);
    confirm_with_ramps(kinematics, path, limits, scan, motion.speed, choice);
    if (!choice.stop_vertices.empty()) {
      // Rare: the blends' own speeds, for the warnings.
      for (CornerSpeed c : corner_speeds(path, kinematics, limits, scan)) {
        if (!std::binary_search(choice.stop_vertices.begin(), choice.stop_vertices.end(), c.vertex))
          continue;
        c.vertex += offset;
        slow.push_back(c);
      }
    }
    return choice;
  } catch (Error& error) {
    if (error.kind() != ErrorKind::workspace) throw;
    const std::size_t line = run.vertices.back().line;
    throw Error(ErrorKind::workspace, "the smoothed path leaves the workspace: " + error.message(),
                SourceLocation{settings_.file_name, line, 0, ""});
  }
}

template <typename K>
double ProgramPlanner::apply_choice(const SpeedChoice& choice, PathMap& map, const Run& run,
                                    RunStats& stats) {
  const MaxSpeedResult& m = choice.max;
  const std::size_t edge = map.edge_at(map.polyline_at(m.where.s));
  const std::size_t line = run.vertices[std::min(edge + 1, run.vertices.size() - 1)].line;
  if (!stats.scanned || m.speed < stats.max_feasible_speed) {
    stats.max_feasible_speed = m.speed;
    stats.binding_limit = to_string(m.binding);
    stats.binding_joint = m.joint;
    stats.binding_line = line;
    stats.binding_position = m.where.position;
  }
  stats.scanned = true;
  stats.lowered = stats.lowered || choice.lowered;
  if (!choice.feasible) {
    stats.feasible = false;
    const char* joint = m.joint < 0 ? "tool" : K::joint_name(m.joint);
    char text[400];
    if (m.speed > 0 && choice.speed <= m.speed)
      std::snprintf(text, sizeof text,
                    "%s run: speed %g mm/s breaks a machine limit during its ramps at %g mm/s^2 "
                    "(a constant %.6g mm/s would hold, bound by %s of %s at %s; lower "
                    "planner.acceleration or use speed_policy: profile)",
                    to_string(run.kind), choice.speed, choice.acceleration, m.speed,
                    to_string(m.binding), joint, point_text(m.where.position).c_str());
    else if (m.speed > 0)
      std::snprintf(text, sizeof text,
                    "%s run: speed %g mm/s breaks a machine limit; the largest feasible constant "
                    "speed is %.6g mm/s, bound by %s of %s at %s",
                    to_string(run.kind), choice.speed, m.speed, to_string(m.binding), joint,
                    point_text(m.where.position).c_str());
    else
      std::snprintf(text, sizeof text,
                    "%s run: speed %g mm/s breaks a machine limit: the ramp acceleration %g mm/s^2 "
                    "alone exceeds %s of %s at %s, whatever the speed (lower "
                    "planner.acceleration or use speed_policy: profile)",
                    to_string(run.kind), choice.speed, choice.acceleration, to_string(m.binding),
                    joint, point_text(m.where.position).c_str());
    if (settings_.strict)
      throw Error(ErrorKind::infeasible, text, SourceLocation{settings_.file_name, line, 0, ""});
    warn(line, text);
  }
  return choice.speed;
}

namespace {

// The cruise speed of a tick pair: both in one cruise of the trapezoid, or in one piece of
// constant speed of the planned profile; 0 otherwise [mm/s]. Its piece cursor moves forward.
class CruiseWindow {
 public:
  CruiseWindow(const Stepper& stepper, bool planned)
      : profile_(stepper.profile()), pieces_(stepper.planned_profile()), planned_(planned) {}

  double speed(double t0, double t1) {
    if (!planned_)
      return profile_.reaches_cruise() && t0 >= profile_.cruise_begin() &&
                     t1 <= profile_.cruise_end()
                 ? profile_.peak_speed()
                 : 0.0;
    const std::size_t i = pieces_.find_piece(t0, piece_);
    piece_ = i;
    if (pieces_.find_piece(t1, i) != i || pieces_.piece(i).a0 != 0 || pieces_.piece(i).j != 0)
      return 0.0;
    return pieces_.piece(i).v0;
  }

 private:
  const TrapezoidProfile<double>& profile_;
  PiecewiseProfile<double> pieces_;
  bool planned_;
  std::size_t piece_ = 0;
};

// Ripple over cruise ticks: distance along the path between consecutive setpoints, the chord
// within one line segment, the path's arc length otherwise: within one blend by a short
// quadrature of the step where that is exact (BasicPath::short_arc_length), else as the
// difference of the arc lengths at the two setpoints, each computed once and kept for the
// next tick. On slicer output most cruise ticks lie on blends, where each costs a quadrature.
class RippleMeter {
 public:
  // |ds / (v Ts) - 1| of the tick pair prev -> sp at cruise speed `cruise` [mm/s] (0: none).
  double measure(const Path& path, const Setpoint& prev, const Setpoint& sp, double cruise,
                 double period) {
    bool have_arc = false;
    double arc = 0;
    double ripple = -1;
    if (cruise > 0) {
      double ds = 0;
      const bool same = sp.segment == prev.segment;
      if (same && path.segment(sp.segment).kind == SegmentKind::line) {
        ds = (sp.position - prev.position).norm();
      } else if (!(same && path.short_arc_length(sp.segment, prev.u, sp.u, ds))) {
        if (!have_prev_arc_)
          prev_arc_ = path.segment(prev.segment).start + path.arc_length(prev.segment, prev.u);
        arc = path.segment(sp.segment).start + path.arc_length(sp.segment, sp.u);
        have_arc = true;
        ds = arc - prev_arc_;
      }
      ripple = std::fabs(ds / (cruise * period) - 1);
    }
    have_prev_arc_ = have_arc;
    prev_arc_ = arc;
    return ripple;
  }

 private:
  bool have_prev_arc_ = false;
  double prev_arc_ = 0;  // path arc length at the previous setpoint, when have_prev_arc_ [mm]
};

// Peak joint jerk over cruise ticks (RunStats::peak_joint_jerk): the last four joint positions
// and how many tick pairs in a row were cruise pairs.
class JerkMeter {
 public:
  // Adds the joint positions q [mm] of a setpoint, `cruise` when its pair with the previous
  // setpoint is a cruise pair, and raises `peak` [mm/s^3] with the window it completes.
  void add(const Eigen::Vector3d& q, bool cruise, double period, Eigen::Vector3d& peak) {
    cruise_pairs_ = cruise ? cruise_pairs_ + 1 : 0;
    for (int i = 0; i < 3; ++i) q_[i] = q_[i + 1];
    q_[3] = q;
    if (cruise_pairs_ < 3) return;
    const Eigen::Vector3d third = q_[3] - 3 * q_[2] + 3 * q_[1] - q_[0];
    peak = peak.cwiseMax(third.cwiseAbs() / (period * period * period));
  }

 private:
  Eigen::Vector3d q_[4] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                           Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  int cruise_pairs_ = 0;
};

}  // namespace

template <typename K>
void ProgramPlanner::step_path(const K& kinematics, const Path& path, const MotionSettings& motion,
                               const RunSpeedPlan* plan, PathMap& map, const Run& run,
                               double s_offset, RunStats& stats, TickRange range) {
  if (plan)
    require_steppable(path, plan->profile.view());
  else
    require_steppable(path, motion);
  using Interpolator = BasicInterpolator<K>;
  Interpolator interpolator =
      plan ? Interpolator(path, plan->profile.view(), kinematics, settings_.stepper)
           : Interpolator(path, motion, kinematics, settings_.stepper);
  CruiseWindow cruise(interpolator.stepper(), plan != nullptr);
  const TickLimits limits{tick_speed_limit(machine_) * (1 + 1e-9),
                          tick_acceleration_limit(machine_) * (1 + 1e-9)};
  RippleMeter ripple;
  JerkMeter jerk;
  std::size_t stretch = 0;
  TickOutput out;
  const Setpoint& sp = out.tool;
  Setpoint prev;
  TickRecord record;
  record.run = stats.index;
  record.kind = run.kind;
  bool have_prev = false;
  TickStatus tick = TickStatus::working;
  // Ticks before range.first are the previous window's: they only carry the meters' history.
  Eigen::Vector3d unstreamed_jerk = Eigen::Vector3d::Zero();
  for (std::int64_t k = 0; tick == TickStatus::working && k <= range.last; ++k) {
    const bool streamed = k >= range.first;
    tick = interpolator.update(out);
    const double l = map.polyline_at(sp.s);
    const std::size_t edge = map.edge_at(l);
    const std::size_t line = run.vertices[std::min(edge + 1, run.vertices.size() - 1)].line;
    if (tick == TickStatus::outside_workspace)
      throw Error(ErrorKind::workspace,
                  outside_text<K>("the smoothed path at", sp.position, out.workspace),
                  SourceLocation{settings_.file_name, line, 0, ""});
    if (is_error(tick)) throw Error(ErrorKind::input, describe(tick));
    record.s = s_offset + sp.s;
    record.position = sp.position;
    record.speed = sp.speed;
    record.joints = out.joints.position;
    record.joint_velocity = out.joints.velocity;
    record.joint_acceleration = out.joints.acceleration;
    record.e = map.e_at(l, edge);
    record.e_rate = map.e_slope(edge) * map.slope() * sp.speed;
    const double cruise_v = have_prev ? cruise.speed(prev.t, sp.t) : 0.0;
    if (!streamed) {
      jerk.add(out.joints.position, cruise_v > 0, settings_.motion.servo_period, unstreamed_jerk);
      ripple.measure(path, prev, sp, cruise_v, settings_.motion.servo_period);
      prev = sp;
      have_prev = true;
      continue;
    }
    check_tick_limits<K>(out, limits, motion, run, line, stats);
    if (have_prev) {
      double asked = motion.speed;
      if (plan) {
        stretch = detail::stretch_at(plan->begin, sp.s, stretch);
        asked = plan->requested[stretch];
      }
      if (sp.speed >= asked * (1 - 1e-6)) stats.at_feed_length += sp.s - prev.s;
      record.requested_speed = asked;
    }
    jerk.add(out.joints.position, cruise_v > 0, settings_.motion.servo_period,
             stats.peak_joint_jerk);
    const double r = ripple.measure(path, prev, sp, cruise_v, settings_.motion.servo_period);
    if (r >= 0) {
      stats.ripple = std::max(stats.ripple, r);
      ++stats.cruise_ticks;
    }
    emit(record);
    ++stats.ticks;
    prev = sp;
    have_prev = true;
  }
}

// Peaks into the run's stats, and the per-tick limit check: a tick over a limit is counted and,
// with --strict and no feasibility scan, refused naming the G-code line.
template <typename K>
void ProgramPlanner::check_tick_limits(const TickOutput& out, const TickLimits& limits,
                                       const MotionSettings& motion, const Run& run,
                                       std::size_t line, RunStats& stats) {
  constexpr bool delta = std::is_same_v<K, LinearDelta>;
  const Setpoint& sp = out.tool;
  const double t = static_cast<double>(next_tick_) * settings_.motion.servo_period;
  const Eigen::Vector3d qd = out.joints.velocity.cwiseAbs(),
                        qdd = out.joints.acceleration.cwiseAbs();
  if (qd.maxCoeff() > stats.peak_joint_velocity.maxCoeff()) stats.peak_velocity_time = t;
  if (qdd.maxCoeff() > stats.peak_joint_acceleration.maxCoeff()) stats.peak_acceleration_time = t;
  stats.peak_joint_velocity = stats.peak_joint_velocity.cwiseMax(qd);
  stats.peak_joint_acceleration = stats.peak_joint_acceleration.cwiseMax(qdd);
  stats.peak_speed = std::max(stats.peak_speed, sp.speed);
  const bool over =
      delta ? (qd.maxCoeff() > limits.speed || qdd.maxCoeff() > limits.acceleration)
            : (sp.velocity.norm() > limits.speed || sp.acceleration.norm() > limits.acceleration);
  if (!over) return;
  ++stats.limit_exceeded_ticks;
  ++totals_.limit_exceeded_ticks;
  if (!settings_.strict || settings_.feasibility_scan) return;
  char text[256];
  std::snprintf(text, sizeof text,
                "at t = %.6g s, %s (%.6g, %.6g, %.6g): joint velocity |qd| = %.6g mm/s "
                "(limit %g), joint acceleration |qdd| = %.6g mm/s^2 (limit %g) at %g mm/s",
                t, to_string(run.kind), sp.position.x(), sp.position.y(), sp.position.z(),
                delta ? qd.maxCoeff() : sp.velocity.norm(), tick_speed_limit(machine_),
                delta ? qdd.maxCoeff() : sp.acceleration.norm(), tick_acceleration_limit(machine_),
                motion.speed);
  throw Error(ErrorKind::infeasible, std::string("machine limit exceeded ") + text,
              SourceLocation{settings_.file_name, line, 0, ""});
}

void ProgramPlanner::plan_extruder(const Run& run) {
  const RunVertex& first = run.vertices.front();
  const RunVertex& last = run.vertices.back();
  const double change = last.e - first.e;
  if (!(std::fabs(change) > 0)) {
    ++totals_.skipped_runs;
    warn(first.line, std::string("skipped a ") + to_string(run.kind) + " without E change");
    return;
  }
  JointState js;
  machine_.visit([&](const auto& kinematics) {
    using K = std::decay_t<decltype(kinematics)>;
    const KinematicsStatus status = kinematics.joint_state(first.position, Eigen::Vector3d::Zero(),
                                                           Eigen::Vector3d::Zero(), js);
    if (status == KinematicsStatus::ok) return;
    WorkspaceCheck check = kinematics.workspace(first.position);
    if (check.status == KinematicsStatus::ok) check.status = status;
    throw Error(ErrorKind::workspace, outside_text<K>("point", first.position, check),
                SourceLocation{settings_.file_name, last.line, 0, ""});
  });
  MotionSettings motion = settings_.motion;
  motion.speed =
      last.feed > 0 ? std::min(last.feed, settings_.travel_speed) : settings_.travel_speed;
  motion.acceleration = requested_acceleration(run, run.vertices.size() - 1);
  const TrapezoidProfile<double> profile(std::fabs(change), motion);

  RunStats stats;
  stats.index = next_run_++;
  stats.kind = run.kind;
  stats.first_line = run.vertices.size() > 1 ? run.vertices[1].line : first.line;
  stats.last_line = last.line;
  stats.vertices = run.vertices.size();
  stats.paths = 1;
  stats.length = std::fabs(change);
  stats.speed = motion.speed;
  stats.speed_used = motion.speed;
  stats.peak_speed = profile.peak_speed();
  stats.start_time = static_cast<double>(next_tick_) * settings_.motion.servo_period;

  TickRecord record;
  record.run = stats.index;
  record.kind = run.kind;
  record.position = first.position;
  record.joints = js.position;
  const double sign = change > 0 ? 1.0 : -1.0;
  for (std::int64_t k = 0; k <= profile.ticks(); ++k) {
    record.e = k >= profile.ticks() ? last.e : first.e + sign * profile.at_tick(k).s;
    emit(record);
    ++stats.ticks;
  }
  stats.duration = totals_.duration - stats.start_time;
  ++totals_.runs;
  sink_->on_run(stats);
}

// The window planner (program_window.cpp) steps and plans paths through these.
template RunSpeedPlan ProgramPlanner::profile_plan<LinearDelta>(const LinearDelta&, const Path&,
                                                                std::size_t, PathMap&, const Run&,
                                                                PathStretches&) const;
template RunSpeedPlan ProgramPlanner::profile_plan<Cartesian>(const Cartesian&, const Path&,
                                                              std::size_t, PathMap&, const Run&,
                                                              PathStretches&) const;
template void ProgramPlanner::step_path<LinearDelta>(const LinearDelta&, const Path&,
                                                     const MotionSettings&, const RunSpeedPlan*,
                                                     PathMap&, const Run&, double, RunStats&,
                                                     TickRange);
template void ProgramPlanner::step_path<Cartesian>(const Cartesian&, const Path&,
                                                   const MotionSettings&, const RunSpeedPlan*,
                                                   PathMap&, const Run&, double, RunStats&,
                                                   TickRange);

}  // namespace steadyfeed
