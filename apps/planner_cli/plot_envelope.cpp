#include "plot_envelope.hpp"

#include <algorithm>

namespace steadyfeed::cli {

void widen(Bucket& into, const Bucket& b) {
  into.t0 = std::min(into.t0, b.t0);
  into.t1 = std::max(into.t1, b.t1);
  into.v_min = std::min(into.v_min, b.v_min);
  into.v_max = std::max(into.v_max, b.v_max);
  into.requested = std::max(into.requested, b.requested);
  for (std::size_t k = 0; k < 3; ++k) {
    into.a_min[k] = std::min(into.a_min[k], b.a_min[k]);
    into.a_max[k] = std::max(into.a_max[k], b.a_max[k]);
    into.jerk[k] = std::max(into.jerk[k], b.jerk[k]);
  }
  into.a_over += b.a_over;
  into.gap_before = into.gap_before || b.gap_before;
}

TimeEnvelope::TimeEnvelope(std::size_t capacity) : capacity_(std::max<std::size_t>(capacity, 16)) {
  buckets_.reserve(capacity_ + 1);
}

void TimeEnvelope::merge_pairs() {
  std::size_t j = 0;
  for (std::size_t i = 0; i < buckets_.size(); i += 2, ++j) {
    Bucket b = buckets_[i];
    if (i + 1 < buckets_.size()) widen(b, buckets_[i + 1]);
    buckets_[j] = b;
  }
  buckets_.resize(j);
  stride_ *= 2;
  in_bucket_ = 0;  // the last bucket may hold fewer ticks: start a fresh one
}

void TimeEnvelope::close() {
  if (!has_open_) return;
  Bucket b;
  b.t0 = open_t0_, b.t1 = open_t1_;
  for (std::size_t k = 0; k < 3; ++k) b.a_min[k] = open_lo_[k], b.a_max[k] = open_hi_[k];
  b.v_min = open_lo_[3], b.v_max = open_hi_[3];
  b.requested = open_hi_[4];
  for (std::size_t k = 0; k < 3; ++k) b.jerk[k] = open_hi_[5 + k];
  b.a_over = open_over_;
  b.gap_before = open_gap_;
  buckets_.push_back(b);
  has_open_ = false;
}

void TimeEnvelope::start(double t, double v, double requested, const Eigen::Vector3d& a,
                         const std::array<double, 3>& jerk, bool over, bool gap_before) {
  close();
  if (buckets_.size() >= capacity_) merge_pairs();
  const double lo[4] = {a(0), a(1), a(2), v};
  const double hi[8] = {a(0), a(1), a(2), v, requested, jerk[0], jerk[1], jerk[2]};
  std::copy(lo, lo + 4, open_lo_);
  std::copy(hi, hi + 8, open_hi_);
  open_t0_ = open_t1_ = t;
  open_over_ = over ? 1 : 0;
  open_gap_ = gap_before;
  has_open_ = true;
  in_bucket_ = 0;
}

void TimeEnvelope::finish() {
  close();
}

std::vector<Bucket> TimeEnvelope::columns(std::size_t n, double t_lo, double t_hi) const {
  std::vector<Bucket> out(n);
  for (Bucket& c : out) c.t0 = 1, c.t1 = 0;
  std::vector<bool> used(n, false);
  const double span = t_hi > t_lo ? t_hi - t_lo : 1;
  for (const Bucket& b : buckets_) {
    const double u = ((b.t0 + b.t1) / 2 - t_lo) / span;
    const std::size_t i = std::min(n - 1, static_cast<std::size_t>(std::max(0.0, u * n)));
    if (!used[i])
      out[i] = b, used[i] = true;
    else
      widen(out[i], b);
  }
  return out;
}

}  // namespace steadyfeed::cli
