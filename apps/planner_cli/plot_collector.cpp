#include "plot_collector.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace steadyfeed::cli {

PlotCollector::PlotCollector(const PlotSelection& selection, double acceleration_limit)
    : selection_(selection),
      limit_(acceleration_limit),
      trace_(trace_points, 0.005),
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

std::array<double, 3> PlotCollector::jerk(const TickRecord& r) {
  // Differences of q, updated in place: d1 = q - q(-1), d2 = d1 - d1(-1), d3 = d2 - d2(-1) is
  // q - 3 q(-1) + 3 q(-2) - q(-3).
  std::array<double, 3> j{};
  const double dt = r.t - last_t_;
  const double scale = dt > 0 ? 1 / (dt * dt * dt) : 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t u = static_cast<std::size_t>(k);
    const double d1 = r.joints(k) - q_[u], d2 = d1 - d1_[u];
    if (q_count_ == 3) j[u] = std::fabs(d2 - d2_[u]) * scale;
    q_[u] = r.joints(k), d1_[u] = d1, d2_[u] = d2;
  }
  if (q_count_ < 3) ++q_count_;
  return j;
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
  const double px = r.position.x(),
               py = selection_.view == PlotView::xz ? r.position.z() : r.position.y();
  ++ticks_;
  run_selected_ = true;
  shown_layer_ = layer;
  shown_z_ = layers_.z();
  if (extruding) {
    if (!has_extruded_) {
      lo_ = hi_ = {px, py};
      z_lo_ = z_hi_ = r.position.z();
      has_extruded_ = true;
    }
    lo_ = lo_.cwiseMin(Eigen::Vector2d(px, py));
    hi_ = hi_.cwiseMax(Eigen::Vector2d(px, py));
    z_lo_ = std::min(z_lo_, r.position.z());
    z_hi_ = std::max(z_hi_, r.position.z());
    if (r.speed > peak_extruding_v_) {
      peak_extruding_v_ = r.speed;
      speed_step_ = std::max(1.0, 0.05 * peak_extruding_v_);
    }
    if (last_selected_) histogram_.add(r.speed, r.speed * (r.t - last_t_));
  }
  if (ticks_ == 1) all_lo_ = all_hi_ = {px, py};
  all_lo_ = all_lo_.cwiseMin(Eigen::Vector2d(px, py));
  all_hi_ = all_hi_.cwiseMax(Eigen::Vector2d(px, py));
  trace_.add(
      {static_cast<float>(px), static_cast<float>(py), static_cast<float>(r.speed), extruding, gap},
      speed_step_);
  const double a_abs = r.joint_acceleration.cwiseAbs().maxCoeff();
  envelope_.add(r.t, r.speed, r.requested_speed, r.joint_acceleration, jerk(r),
                a_abs > clip_factor * limit_, gap);
  if (a_abs > limit_ * (1 + 1e-9)) count_over_limit(r, px, py);
  over_before_ = a_abs > limit_ * (1 + 1e-9);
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
  trace_.finish();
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
