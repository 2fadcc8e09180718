#include "plot_collector.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace steadyfeed::cli {

PlotCollector::PlotCollector(const PlotSelection& selection, double acceleration_limit)
    : selection_(selection),
      limit_(acceleration_limit),
      over_level_(acceleration_limit * (1 + 1e-9)),
      clip_level_(clip_factor * acceleration_limit),
      layers_view_(selection.view == PlotView::layers),
      xz_(selection.view == PlotView::xz),
      trace_(layers_view_ ? 64 : trace_points, 0.005),
      gallery_(layer_budget, layer_points, 0.005),
      envelope_(time_buckets),
      everything_(!selection.time && !selection.layer_index && !selection.layer_z) {
  marks_.reserve(4 * max_marks + 1);
}

bool PlotCollector::selected(const TickRecord& r, long layer) const {
  const PlotSelection& s = selection_;
  if (s.time) return r.t >= s.time->first && r.t <= s.time->second;
  if (s.layer_index) return layer == *s.layer_index;
  if (s.layer_z)
    return layer >= 0 && std::fabs(layers_.z() - *s.layer_z) <= PlotSelection::layer_z_tolerance;
  return true;
}

Eigen::Vector2d PlotCollector::project(const Eigen::Vector3d& p) const {
  return {p.x(), selection_.view == PlotView::xz ? p.z() : p.y()};
}

inline std::array<double, 3> PlotCollector::jerk(const TickRecord& r) {
  // Differences of q, updated in place: d1 = q - q(-1), d2 = d1 - d1(-1), d3 = d2 - d2(-1) is
  // q - 3 q(-1) + 3 q(-2) - q(-3). Straight-line code over the three joints, so that it stays in
  // registers (about a third of the instructions of a loop with a test inside).
  const double dt = r.t - last_t_;
  // The period changes only in its last bits from tick to tick: the division (whose latency
  // the rest of the tick waited for) is redone only when it changes by more than 1e-9 of itself,
  // which moves the jerk by less than 3e-9 of itself.
  if (std::fabs(dt - jerk_dt_) > 1e-9 * jerk_dt_)
    jerk_dt_ = dt, jerk_scale_ = dt > 0 ? 1 / (dt * dt * dt) : 0;
  const double scale = q_count_ == 3 ? jerk_scale_ : 0;
  const double q0 = r.joints(0), q1 = r.joints(1), q2 = r.joints(2);
  const double a0 = q0 - q_[0], a1 = q1 - q_[1], a2 = q2 - q_[2];
  const double b0 = a0 - d1_[0], b1 = a1 - d1_[1], b2 = a2 - d1_[2];
  const std::array<double, 3> j{std::fabs(b0 - d2_[0]) * scale, std::fabs(b1 - d2_[1]) * scale,
                                std::fabs(b2 - d2_[2]) * scale};
  q_ = {q0, q1, q2}, d1_ = {a0, a1, a2}, d2_ = {b0, b1, b2};
  if (q_count_ < 3) ++q_count_;
  return j;
}

inline void PlotCollector::extrusion_tick(const TickRecord& r, double x, double y) {
  const double z = r.position.z();
  if (!has_extruded_) {
    lo_ = hi_ = {x, y};
    z_lo_ = z_hi_ = z;
    has_extruded_ = true;
  }
  lo_ = lo_.cwiseMin(Eigen::Vector2d(x, y));
  hi_ = hi_.cwiseMax(Eigen::Vector2d(x, y));
  z_lo_ = std::min(z_lo_, z);
  z_hi_ = std::max(z_hi_, z);
  if (r.speed > peak_extruding_v_) {
    peak_extruding_v_ = r.speed;
    speed_step_ = std::max(1.0, 0.05 * peak_extruding_v_);
  }
  if (last_selected_) histogram_.add(r.speed, r.speed * (r.t - last_t_));
}

void PlotCollector::layer_tick(const TickRecord& r, long layer, double x, double y, bool extruding,
                               bool gap) {
  if (layer < 0) return;  // before the first extrusion: in no layer
  if (layer != gallery_layer_) {
    // The travel into a layer belongs to the layer before (LayerTracker): the held tick ends it.
    if (gallery_layer_ >= 0) feed_.flush(gallery_.trace());
    gallery_.start(layer, layers_.z());
    gallery_layer_ = layer;
  }
  if (extruding) gallery_.extruded(x, y, r.position.z());
  feed_.add(gallery_.trace(), x, y, r.speed, extruding, gap, speed_step_);
}

void PlotCollector::add(const TickRecord& r) {
  const long layer = layers_.add(r);
  if (!everything_ && !selected(r, layer)) {
    last_selected_ = false;
    q_count_ = 0;
    return;
  }
  const bool gap = !last_selected_ && ticks_ > 0;
  if (!last_selected_) q_count_ = 0;
  const bool extruding = r.kind == RunKind::extrusion;
  const double px = r.position.x(), py = xz_ ? r.position.z() : r.position.y();
  ++ticks_;
  run_selected_ = true;
  shown_layer_ = layer;
  shown_z_ = layers_.z();
  if (extruding) extrusion_tick(r, px, py);
  if (ticks_ == 1) all_lo_ = all_hi_ = {px, py};
  all_lo_ = all_lo_.cwiseMin(Eigen::Vector2d(px, py));
  all_hi_ = all_hi_.cwiseMax(Eigen::Vector2d(px, py));
  if (layers_view_)
    layer_tick(r, layer, px, py, extruding, gap);
  else
    feed_.add(trace_, px, py, r.speed, extruding, gap, speed_step_);
  const Eigen::Vector3d& a = r.joint_acceleration;
  const double a_abs = std::max({std::fabs(a(0)), std::fabs(a(1)), std::fabs(a(2))});
  envelope_.add(r.t, r.speed, r.requested_speed, a, jerk(r), a_abs > clip_level_, gap);
  const bool over = a_abs > over_level_;
  if (over) count_over_limit(r, px, py);
  over_before_ = over;
  last_selected_ = true;
  last_t_ = r.t;
}

void PlotCollector::count_over_limit(const TickRecord& r, double x, double y) {
  ++over_limit_;
  if (!over_before_ || run_marks_.empty())
    run_marks_.push_back({x, y, 0, true, fmt::format("t = {:.3f} s", r.t)});
  run_marks_.back().depth += 1;
}

void PlotCollector::add_mark(PlotMark mark) {
  marks_.push_back(std::move(mark));
  if (marks_.size() > 4 * max_marks) prune_marks();
}

void PlotCollector::prune_marks() {
  // Keep the deepest dips and the longest limit streaks, max_marks of each.
  const auto kind_then_depth = [](const PlotMark& a, const PlotMark& b) {
    return a.limit != b.limit ? a.limit < b.limit : a.depth > b.depth;
  };
  std::sort(marks_.begin(), marks_.end(), kind_then_depth);
  std::vector<PlotMark> kept;
  std::size_t dips = 0, limits = 0;
  for (PlotMark& m : marks_) {
    if ((m.limit ? limits++ : dips++) >= max_marks) continue;
    if (!m.limit && dips == max_marks) dip_floor_ = m.depth;
    kept.push_back(std::move(m));
  }
  marks_.swap(kept);
}

void PlotCollector::on_run(const RunStats& stats) {
  // The panel draws no detail finer than output_tolerance pixels of the extruded box, which only
  // grows: the trace needs none either.
  if (has_extruded_) {
    const Eigen::Vector2d span = hi_ - lo_;
    if (layers_view_)
      gallery_.raise_tolerance(0.7 * output_tolerance * std::max(span.x(), span.y()) / layer_width);
    else
      trace_.raise_tolerance(0.7 * output_tolerance *
                             std::max(span.x() / path_width, span.y() / path_height));
  }
  if (run_selected_) {
    const std::string lines = stats.first_line == stats.last_line
                                  ? fmt::format("line {}", stats.first_line)
                                  : fmt::format("lines {}-{}", stats.first_line, stats.last_line);
    for (const SpeedDip& d : stats.dips) {
      const double depth = d.requested > 0 ? 1 - d.speed / d.requested : 0;
      if (depth <= dip_floor_) continue;  // would not be kept
      const Eigen::Vector2d p = project(d.position);
      const std::string joint = d.joint >= 0 ? fmt::format(" (joint {})", d.joint + 1) : "";
      add_mark({p.x(), p.y(), depth, false,
                fmt::format("line {}: {:.1f} of {:.1f} mm/s, {}{} binds", d.line, d.speed,
                            d.requested, d.limit, joint)});
    }
    for (PlotMark& m : run_marks_) {
      m.text = fmt::format("{}: {:g} ticks above the acceleration limit {:g} mm/s^2, run {} ({})",
                           m.text, m.depth, limit_, stats.index, lines);
      add_mark(std::move(m));
    }
  }
  run_marks_.clear();
  run_selected_ = false;
}

void PlotCollector::finish() {
  envelope_.finish();
  if (layers_view_) {
    if (gallery_layer_ >= 0) feed_.flush(gallery_.trace());
    gallery_.finish();
  } else {
    feed_.flush(trace_);
    trace_.finish();
  }
}

std::array<double, 3> PlotCollector::peak_acceleration() const {
  std::array<double, 3> p{};
  for (const Bucket& b : envelope_.buckets())
    for (std::size_t k = 0; k < 3; ++k) p[k] = std::max({p[k], b.a_max[k], -b.a_min[k]});
  return p;
}

double PlotCollector::peak_speed() const {
  double v = 0;
  for (const Bucket& b : envelope_.buckets()) v = std::max(v, b.v_max);
  return v;
}

}  // namespace steadyfeed::cli
