// Long runs through a moving window (ProgramSettings::window_vertices, profile policy). A window
// is planned as every path is, from rest to rest, on a stretch of the run's vertices. The next
// window starts some vertices before the current one ends; where the two plans agree (the same
// stretches, caps and accelerations, the same junction speeds for four junctions in a row, none
// of them lowered by the current window's stop at its end) neither end is felt any more, and
// the run is handed over there: the current window streams its ticks up to that point, the next
// one is delayed by a fraction of a tick so that its ticks fall on the run's, and streams from
// there. Exact stops (near-reversals) inside a window end everything before them for good.
// Planning time: allocates and throws like the rest of ProgramPlanner.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "program_parts.hpp"
#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/plan/checks.hpp"
#include "steadyfeed/plan/feed_planner.hpp"
#include "steadyfeed/plan/run_speed_plan.hpp"

namespace steadyfeed {

using program_detail::PathStretches;
using program_detail::record_dips;
using program_detail::record_lowest_binding;
using program_detail::require_reachable;
using program_detail::StretchRange;

namespace {

// The first window's size: small, so that the first setpoints leave soon; each hand-over
// doubles it up to ProgramSettings::window_vertices [count].
constexpr std::size_t first_window_vertices = 256;
// Consecutive agreeing junctions a hand-over needs, at least [count].
constexpr int agreeing_junctions = 4;

// Time [s] at which `profile` passes arc length s.
double time_at(const PlannedProfile& profile, double s) {
  const std::size_t k = detail::piece_at(profile, s);
  const ProfilePiece<double>& q = profile.pieces[k];
  const double next = k + 1 < profile.pieces.size() ? profile.pieces[k + 1].t0 : profile.end_time;
  return q.t0 + detail::time_on(q, s, next - q.t0);
}

// Delays a profile by `shift` [s] with a rest before it, keeping it a rest-to-rest profile that
// ends on a whole tick.
void delay_profile(PlannedProfile& profile, double shift) {
  if (!(shift > 0)) return;
  for (ProfilePiece<double>& q : profile.pieces) q.t0 += shift;
  profile.pieces.insert(profile.pieces.begin(), ProfilePiece<double>{0.0, 0.0, 0.0, 0.0, 0.0});
  const double end = profile.end_time + shift;
  profile.ticks = static_cast<std::int64_t>(detail::whole_ticks(end / profile.period));
  profile.end_time = std::min(end, static_cast<double>(profile.ticks) * profile.period);
}

bool same(double a, double b, double relative) {
  return std::fabs(a - b) <= relative * std::max({std::fabs(a), std::fabs(b), 1e-300}) ||
         (std::isinf(a) && a == b);
}

// Stretch i of `a` and stretch j of `b` ask for the same motion [-].
bool same_stretch(const RunSpeedPlan& a, std::size_t i, const RunSpeedPlan& b, std::size_t j) {
  const SpeedStretch &x = a.stretches[i], &y = b.stretches[j];
  return same(x.cap, y.cap, 1e-12) && same(x.acceleration, y.acceleration, 1e-12) &&
         x.jerk == y.jerk && same(a.requested[i], b.requested[j], 1e-12);
}

}  // namespace

// One window of a long run: the rest-to-rest paths built on run vertices [first, last], their
// plans, its own copy of those vertices (indices in paths and stretches are local to it), and
// how its first path is entered from the previous window.
struct ProgramPlanner::Window {
  std::size_t first = 0, last = 0;  // run vertices it was built on [-]
  Run run;                          // those vertices
  RunPolyline line;                 // their points, run polyline length and E [mm]
  std::vector<PlannedPath> paths;   // from rest to rest, split at exact stops
  std::vector<RunSpeedPlan> plans;  // one per path
  std::vector<PathStretches> stretches;
  bool entered = false;           // paths[0] continues the previous window, not from rest
  double entry_s = 0;             // arc length in paths[0] of the hand-over [mm]
  double entry_tick = 0;          // run tick (fractional) at which the tool passes it [-]
  std::size_t entry_stretch = 0;  // stretch of plans[0] beginning there [-]
  std::int64_t origin = 0;        // run tick of paths[0]'s tick 0 [-]
  std::int64_t first_tick = 0;    // paths[0]'s first streamed tick [-]
  double s_origin = 0;            // run arc length at paths[0]'s start [mm]
};

// A run planned window by window (or, for the other policies, joined from its pieces).
struct ProgramPlanner::OpenRun {
  Run buffer;                    // run vertices from `base` on
  std::vector<double> length;    // polyline length from the run's start at each [mm]
  std::size_t base = 0;          // run index of buffer.vertices[0]
  bool windowed = false;         // else the pieces are joined and planned whole at the end
  bool inserted = false;         // a travel the planner added
  RunStats stats;                // for the sink's on_run() at the end
  PathDiagnostics diagnostics;   // of the corners streamed
  std::unique_ptr<Window> cur;   // planned, streamed up to its entry at most
  std::uint64_t start_tick = 0;  // program tick of the run's first record [-]
  double s_end = 0;              // run arc length of the paths streamed to rest [mm]
  std::size_t size = first_window_vertices;  // vertices of the next window [count]
  std::size_t overlap = 0;  // ... of it before the current one's end, 0: end_overlap() [count]
  double lowest_cap = std::numeric_limits<double>::infinity();  // streamed stretches [mm/s]
  bool capped_before = false;  // the last stretch streamed was capped by a limit (record_dips)
  bool skipped = false;        // nothing of the run could be built

  std::int64_t run_tick(std::uint64_t next_tick) const {
    return static_cast<std::int64_t>(next_tick - start_tick);
  }
  // Lets go of the vertices before run vertex v, which no window needs any more.
  void drop_before(std::size_t v) {
    const auto count = static_cast<std::ptrdiff_t>(v - base);
    buffer.vertices.erase(buffer.vertices.begin(), buffer.vertices.begin() + count);
    length.erase(length.begin(), length.begin() + count);
    base = v;
  }
};

// Here, where OpenRun is complete.
ProgramPlanner::ProgramPlanner(ProgramSettings settings, const Machine& machine, TickSink& sink)
    : settings_(std::move(settings)), machine_(machine), sink_(&sink) {
  validate(settings_.motion);
  MotionSettings travel = settings_.motion;
  travel.speed = settings_.travel_speed;
  validate(travel);
}

ProgramPlanner::~ProgramPlanner() = default;

void ProgramPlanner::open_run(Run&& run, bool inserted) {
  open_ = std::make_unique<OpenRun>();
  OpenRun& o = *open_;
  o.inserted = inserted;
  o.windowed = plans_in_windows(run.kind);
  if (!o.windowed) {
    o.buffer = std::move(run);
    if (!o.buffer.continues) close_run();
    return;
  }
  o.buffer.kind = run.kind;
  o.size = std::min(first_window_vertices, settings_.window_vertices);
  o.start_tick = next_tick_;
  RunStats& stats = o.stats;
  stats.index = next_run_++;
  stats.kind = run.kind;
  stats.inserted = inserted;
  stats.first_line = run.vertices.size() > 1 ? run.vertices[1].line : run.vertices.front().line;
  stats.start_time = static_cast<double>(next_tick_) * settings_.motion.servo_period;
  stats.paths = 0;
  continue_run(std::move(run));
}

void ProgramPlanner::plan_points(const std::vector<ListedPoint>& points, bool more) {
  if (!open_ && !more) return plan_points(points);
  if (!open_) listed_ = {totals_.skipped_runs, 0};
  listed_.points += points.size();
  Run piece;
  piece.kind = RunKind::extrusion;
  piece.continues = more;
  if (open_) piece.vertices.push_back(open_->buffer.vertices.back());
  for (const ListedPoint& p : points) piece.vertices.push_back(listed_vertex(p));
  if (open_)
    continue_run(std::move(piece));
  else
    open_run(std::move(piece), false);
  if (!more && totals_.skipped_runs != listed_.skipped)
    throw Error(ErrorKind::input,
                "a point list needs at least two distinct points, got " +
                    std::to_string(listed_.points) + " points",
                SourceLocation{settings_.file_name, 0, 0, ""});
}

void ProgramPlanner::continue_run(Run&& run) {
  OpenRun& o = *open_;
  const bool final = !run.continues;
  if (!o.windowed) {
    std::vector<RunVertex>& v = o.buffer.vertices;
    v.insert(v.end(), run.vertices.begin() + (v.empty() ? 0 : 1), run.vertices.end());
    o.buffer.continues = run.continues;
    if (final) close_run();
    return;
  }
  try {
    machine_.visit([&](const auto& kinematics) { take_piece(kinematics, run, final); });
  } catch (...) {
    open_.reset();  // the run is given up: the next run starts afresh
    throw;
  }
  if (final) close_run();
}

// Holds a piece's vertices (checked against the workspace) and plans and streams what they
// decide.
template <typename K>
void ProgramPlanner::take_piece(const K& kinematics, const Run& run, bool final) {
  OpenRun& o = *open_;
  std::vector<RunVertex>& held = o.buffer.vertices;
  for (std::size_t i = held.empty() ? 0 : 1; i < run.vertices.size(); ++i) {
    const RunVertex& v = run.vertices[i];
    require_reachable(kinematics, v, settings_.file_name);
    o.length.push_back(held.empty() ? 0.0
                                    : o.length.back() + (v.position - held.back().position).norm());
    held.push_back(v);
    if (o.base + held.size() > 1)
      o.stats.speed = std::max(o.stats.speed, requested_feed(o.buffer, held.size() - 1));
    o.stats.last_line = v.line;
  }
  advance_window(kinematics, final);
}

void ProgramPlanner::close_run() {
  const std::unique_ptr<OpenRun> o = std::move(open_);
  if (!o->windowed) {
    Run run = std::move(o->buffer);
    run.continues = false;
    if (run.vertices.empty()) return;
    if (run.kind == RunKind::retraction || run.kind == RunKind::unretraction)
      plan_extruder(run);
    else
      plan_motion(run, o->inserted);
    return;
  }
  if (o->skipped) {
    --next_run_;  // as a whole run that cannot be built, it takes no index
    return;
  }
  RunStats& stats = o->stats;
  stats.vertices = o->base + o->buffer.vertices.size();
  stats.polyline_length = o->length.empty() ? 0.0 : o->length.back();
  stats.max_deviation = o->diagnostics.max_deviation;
  stats.blended = o->diagnostics.blended;
  stats.capped = o->diagnostics.capped;
  stats.stops = o->diagnostics.stops;
  if (std::isfinite(o->lowest_cap)) stats.speed_used = o->lowest_cap;
  finish_run(o->buffer, o->diagnostics, o->s_end, stats);
}

template <typename K>
std::unique_ptr<ProgramPlanner::Window> ProgramPlanner::plan_window(const K& kinematics,
                                                                    std::size_t first,
                                                                    std::size_t last) const {
  const OpenRun& o = *open_;
  auto w = std::make_unique<Window>();
  w->first = first;
  w->last = last;
  w->run.kind = o.buffer.kind;
  for (std::size_t v = first; v <= last; ++v) {
    const RunVertex& x = o.buffer.vertices[v - o.base];
    w->run.vertices.push_back(x);
    w->line.points.push_back(x.position);
    w->line.length.push_back(o.length[v - o.base]);
    w->line.e.push_back(x.e);
  }
  PathSettings path = settings_.path;
  path.overrides.clear();
  for (const BlendOverride& b : settings_.path.overrides)
    if (b.vertex >= first && b.vertex <= last)
      path.overrides.push_back({b.vertex - first, b.blend});
  build_pieces(w->line.points, {}, path, w->paths);
  w->plans.reserve(w->paths.size());
  w->stretches.resize(w->paths.size());
  for (std::size_t i = 0; i < w->paths.size(); ++i) {
    const PlannedPath& p = w->paths[i];
    PathMap map = path_map(p, w->line);
    w->plans.push_back(profile_plan(kinematics, p.path, p.offset, map, w->run, w->stretches[i]));
  }
  return w;
}

namespace {

// Enters window `w` at arc length s of its first path, which the tool passes at the
// (fractional) run tick x: its profile is delayed so that its ticks fall on the run's, and its
// first streamed tick is run tick `next`.
template <typename Window>
void enter(Window& w, double s, double x, std::int64_t next, std::size_t stretch) {
  PlannedProfile& profile = w.plans[0].profile;
  const double ts = profile.period;
  const double start = x - time_at(profile, s) / ts;  // run tick of the profile's t = 0
  const double origin = std::floor(start);
  delay_profile(profile, (start - origin) * ts);
  w.entered = true;
  w.entry_s = s;
  w.entry_tick = x;
  w.entry_stretch = stretch;
  w.origin = static_cast<std::int64_t>(origin);
  w.first_tick = next - w.origin;
}

// Corners of `path` (its run vertex offset + CornerReport::vertex) in [begin, end) into `d`.
void count_corners(const Path& path, std::size_t offset, std::size_t begin, std::size_t end,
                   PathDiagnostics& d) {
  for (const CornerReport& c : path.corners()) {
    const std::size_t v = offset + c.vertex;
    if (v < begin || v >= end) continue;
    if (c.kind == CornerKind::stop) ++d.stops;
    if (c.kind == CornerKind::collinear) ++d.collinear;
    if (c.kind != CornerKind::blended) continue;
    ++d.blended;
    if (c.capped) ++d.capped;
    d.max_deviation = std::max(d.max_deviation, c.deviation);
  }
}

}  // namespace

// Vertices the next window should start before the end of `w`: twice those over which w's stop
// at its end lowers its junction speeds (the next window's start from rest needs about as many
// to reach the same speeds), and a few more.
std::size_t ProgramPlanner::end_overlap(const Window& w) {
  const RunSpeedPlan& plan = w.plans.back();
  const PathStretches& st = w.stretches.back();
  const std::vector<double> stopped = junction_speeds(plan.stretches);
  const std::vector<double> free =
      junction_speeds(plan.stretches, std::numeric_limits<double>::infinity());
  std::size_t i = plan.stretches.size();  // first junction of the end's reach, then its stretch
  while (i > 0 && stopped[i - 1] != free[i - 1]) --i;
  const std::size_t affected = w.last - (w.first + st.vertex[std::min(i, st.vertex.size() - 1)]);
  return 2 * affected + 8;
}

template <typename K>
void ProgramPlanner::step_window_path(const K& kinematics, Window& w, std::size_t i,
                                      TickRange range, StretchRange stretches,
                                      std::size_t vertex_end) {
  OpenRun& o = *open_;
  const PlannedPath& p = w.paths[i];
  const RunSpeedPlan& plan = w.plans[i];
  const bool entered = i == 0 && w.entered;
  record_lowest_binding(plan, w.stretches[i], w.run, o.stats, stretches);
  if (!entered) o.capped_before = false;  // a path from rest starts its own dips
  record_dips(plan, w.stretches[i], w.run, o.stats, stretches, o.capped_before);
  for (std::size_t j = stretches.first; j < std::min(stretches.end, plan.stretches.size()); ++j)
    o.lowest_cap = std::min(o.lowest_cap, plan.stretches[j].cap);
  const std::size_t vertex_begin =
      entered ? w.first + w.stretches[0].vertex[w.entry_stretch] : w.first + p.first;
  count_corners(p.path, w.first + p.offset, vertex_begin, vertex_end, o.diagnostics);
  const double s_offset = i == 0 ? w.s_origin : o.s_end;
  PathMap map = path_map(p, w.line);
  MotionSettings motion = settings_.motion;
  motion.speed = std::isfinite(o.lowest_cap) ? o.lowest_cap : motion.speed;
  step_path(kinematics, p.path, motion, &plan, map, w.run, s_offset, o.stats, range);
  if (range.last != TickRange{}.last) return;
  o.s_end = s_offset + p.path.length();
  ++o.stats.paths;
}

// Where the run passes from one window to the next: the stretch of each that begins there and
// the time the current one reaches it [s].
struct program_detail::HandOver {
  std::size_t cur = 0, next = 0;
  double time = 0;
};

namespace {

using program_detail::HandOver;

// The first junction past `cur`'s entry where both plans agree (module comment), a few ticks
// into the agreement so that the tick before the hand-over agrees too (the meters see it as
// the first streamed tick's predecessor). `cur` holds one path here (advance_window() streams
// those before a stop).
template <typename Window>
std::optional<HandOver> find_hand_over(const Window& cur, const Window& next) {
  const RunSpeedPlan& pc = cur.plans[0];
  const PathStretches& sc = cur.stretches[0];
  const RunSpeedPlan& pn = next.plans[0];
  const PathStretches& sn = next.stretches[0];
  const std::vector<double> wc = junction_speeds(pc.stretches);
  const std::vector<double> wc_free =
      junction_speeds(pc.stretches, std::numeric_limits<double>::infinity());
  const std::vector<double> wn = junction_speeds(pn.stretches);
  const double tol = 1e-9 * std::max(1.0, pc.profile.length);
  // The first blend of the next window, and the same blend in this one.
  std::size_t j = 0;
  while (j < sn.blend.size() && !sn.blend[j]) ++j;
  if (j == sn.blend.size()) return std::nullopt;
  const std::size_t vertex = next.first + sn.vertex[j];
  std::size_t i = cur.entered ? cur.entry_stretch + 1 : 0;
  while (i < sc.blend.size() && !(sc.blend[i] && cur.first + sc.vertex[i] == vertex)) ++i;
  if (i == sc.blend.size()) return std::nullopt;
  const double shift = sc.begin[i] - sn.begin[j];
  const double ts = pc.profile.period;
  int agreeing = 0;
  for (; i < sc.blend.size() && j < sn.blend.size(); ++i, ++j) {
    const bool matched = sc.blend[i] == sn.blend[j] &&
                         cur.first + sc.vertex[i] == next.first + sn.vertex[j] &&
                         std::fabs(sc.begin[i] - sn.begin[j] - shift) <= tol &&
                         std::fabs(pc.stretches[i].length - pn.stretches[j].length) <= tol;
    if (!matched) return std::nullopt;
    const bool agrees =
        same_stretch(pc, i, pn, j) && same(wc[i], wn[j], 1e-9) && wc[i] == wc_free[i] && wc[i] > 0;
    agreeing = agrees ? agreeing + 1 : 0;
    if (agreeing < agreeing_junctions) continue;
    if (sc.begin[i] - sc.begin[i + 1 - agreeing] < 3 * wc[i] * ts) continue;
    const double time = time_at(pc.profile, sc.begin[i]);
    if (std::floor(time / ts) < static_cast<double>(cur.first_tick)) continue;  // before entry
    return HandOver{i, j, time};
  }
  return std::nullopt;
}

}  // namespace

// Streams the current window up to the hand-over and enters `next` there.
template <typename K>
void ProgramPlanner::hand_over(const K& kinematics, const HandOver& h, Window& next) {
  OpenRun& o = *open_;
  Window& cur = *o.cur;
  const PathStretches& sc = cur.stretches[0];
  const double ts = cur.plans[0].profile.period;
  const auto last = static_cast<std::int64_t>(std::floor(h.time / ts));
  step_window_path(kinematics, cur, 0, TickRange{cur.first_tick, last},
                   StretchRange{cur.entered ? cur.entry_stretch : 0, h.cur},
                   cur.first + sc.vertex[h.cur]);
  const double s_next = next.stretches[0].begin[h.next];
  enter(next, s_next, static_cast<double>(cur.origin) + h.time / ts, o.run_tick(next_tick_),
        h.next);
  next.s_origin = cur.s_origin + sc.begin[h.cur] - s_next;
}

// Plans the window that starts from rest at the first vertex held, up to run vertex `last`.
// Vertices that cannot be built into a path (all at one point) are waited on while more may
// come; at the run's end they are skipped as a whole run would be (a warning), or end the run
// after what was streamed. Returns whether a window was planned.
template <typename K>
bool ProgramPlanner::start_window(const K& kinematics, std::size_t last, bool final) {
  OpenRun& o = *open_;
  try {
    o.cur = plan_window(kinematics, o.base, last);
  } catch (const Error& error) {
    if (error.kind() != ErrorKind::input) throw;
    if (!final) {
      o.size = 2 * (last - o.base + 1);  // wait for more vertices
      return false;
    }
    if (o.stats.ticks == 0) {
      o.skipped = true;
      ++totals_.skipped_runs;
      warn(o.stats.first_line, std::string("skipped a ") + to_string(o.buffer.kind) +
                                   " run that cannot be built: " + error.message());
    }
    return false;
  }
  o.cur->origin = o.run_tick(next_tick_);
  o.cur->s_origin = o.s_end;
  return true;
}

template <typename K>
void ProgramPlanner::advance_window(const K& kinematics, bool final) {
  OpenRun& o = *open_;
  for (;;) {
    const std::size_t held_last = o.base + o.buffer.vertices.size() - 1;
    if (!o.cur) {
      if (!final && held_last - o.base + 1 < o.size) return;
      if (!start_window(kinematics, std::min(held_last, o.base + o.size - 1), final)) return;
    }
    Window& cur = *o.cur;
    const bool ends_run = final && cur.last == held_last;
    stream_to_last_stop(kinematics, cur, ends_run);
    if (ends_run) {
      o.cur.reset();
      return;
    }
    if (cur.paths.size() > 1) {  // what follows the last stop starts from rest
      o.drop_before(cur.first + cur.paths.back().first);
      o.cur.reset();
      continue;
    }
    if (!next_window(kinematics, held_last, final)) return;
  }
}

// Streams the paths of `w` before its last exact stop, which nothing after it changes, or all
// of them when `all` (the window ends the run).
template <typename K>
void ProgramPlanner::stream_to_last_stop(const K& kinematics, Window& w, bool all) {
  const std::size_t n = w.paths.size();
  for (std::size_t i = 0; i + 1 < n || (all && i < n); ++i) {
    const bool entered = i == 0 && w.entered;
    step_window_path(kinematics, w, i, TickRange{entered ? w.first_tick : 0, TickRange{}.last},
                     StretchRange{entered ? w.entry_stretch : 0},
                     std::numeric_limits<std::size_t>::max());
  }
}

// Plans the next window, started `overlap` vertices before the current one's end (but after its
// entry), and hands over to it; else asks for a longer overlap, or makes the current window
// longer. False when only more input can help.
template <typename K>
bool ProgramPlanner::next_window(const K& kinematics, std::size_t held_last, bool final) {
  OpenRun& o = *open_;
  const Window& cur = *o.cur;
  const std::size_t low =
      cur.entered ? cur.first + cur.stretches[0].vertex[cur.entry_stretch] : cur.first;
  if (o.overlap == 0) o.overlap = end_overlap(cur);
  const std::size_t start = std::max(cur.last > o.overlap ? cur.last - o.overlap : 0, low);
  const std::size_t want = start + o.size - 1;
  if (want > held_last && !final) return false;
  std::unique_ptr<Window> next;
  try {
    next = plan_window(kinematics, start, std::min(want, held_last));
  } catch (const Error& error) {  // its vertices all at one point: a longer overlap helps
    if (error.kind() != ErrorKind::input) throw;
  }
  const std::optional<HandOver> h = next ? find_hand_over(cur, *next) : std::nullopt;
  if (h) {
    hand_over(kinematics, *h, *next);
    o.drop_before(next->first);
    o.cur = std::move(next);
    o.size = std::min(2 * o.size, settings_.window_vertices);
    o.overlap = 0;
    return true;
  }
  if (start > low) {
    o.overlap *= 2;
    return true;
  }
  return grow_window(kinematics, held_last);
}

// The current window, too short to decide anything, planned again up to `size` vertices
// further, with the same entry. False when no more vertices are held.
template <typename K>
bool ProgramPlanner::grow_window(const K& kinematics, std::size_t held_last) {
  OpenRun& o = *open_;
  const Window& cur = *o.cur;
  const std::size_t grown = std::min(cur.last + o.size, held_last);
  if (grown == cur.last) return false;
  std::unique_ptr<Window> longer = plan_window(kinematics, cur.first, grown);
  if (cur.entered)
    enter(*longer, cur.entry_s, cur.entry_tick, cur.origin + cur.first_tick, cur.entry_stretch);
  else
    longer->origin = cur.origin;
  longer->s_origin = cur.s_origin;
  o.cur = std::move(longer);
  // The overlap was doubled back to the entry: kept, the next window would start there again,
  // the same window as the round before, and could not agree any better.
  o.overlap = 0;
  return true;
}

}  // namespace steadyfeed
