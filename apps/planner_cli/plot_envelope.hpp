#pragma once
// The time series of a plot as min/max buckets: every tick lands in one bucket, and when the
// buckets fill, neighbours merge in pairs, so the extremes of every tick survive at any length
// (the envelope a waveform viewer draws) in bounded memory.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace steadyfeed::cli {

// The extremes of the ticks of one time span.
struct Bucket {
  double t0 = 0, t1 = 0;          // first and last tick [s]
  double v_min = 0, v_max = 0;    // path speed [mm/s]
  double requested = 0;           // highest requested feed [mm/s]
  std::array<double, 3> a_min{};  // joint accelerations qdd_i [mm/s^2]
  std::array<double, 3> a_max{};
  std::array<double, 3> jerk{};  // largest |third difference of q_i| / Ts^3 [mm/s^3]
  std::uint64_t a_over = 0;      // ticks with a |qdd_i| above the panel's clip level [count]
  bool gap_before = false;       // the selection skipped ticks before this bucket [-]
};

class TimeEnvelope {
 public:
  // Keeps between capacity / 2 and capacity buckets [count].
  explicit TimeEnvelope(std::size_t capacity);
  // One tick: time [s], speed and requested feed [mm/s], qdd [mm/s^2], |jerk| [mm/s^3], whether
  // a |qdd_i| is above the clip level, whether ticks were skipped before it.
  void add(double t, double v, double requested, const Eigen::Vector3d& a,
           const std::array<double, 3>& jerk, bool over, bool gap_before) {
    if (in_bucket_ == 0 || gap_before) {
      start(t, v, requested, a, jerk, over, gap_before);
    } else {
      Bucket& b = buckets_.back();
      b.t1 = t;
      b.v_min = std::min(b.v_min, v);
      b.v_max = std::max(b.v_max, v);
      b.requested = std::max(b.requested, requested);
      for (int i = 0; i < 3; ++i) {
        const std::size_t u = static_cast<std::size_t>(i);
        b.a_min[u] = std::min(b.a_min[u], a(i));
        b.a_max[u] = std::max(b.a_max[u], a(i));
        b.jerk[u] = std::max(b.jerk[u], jerk[u]);
      }
      b.a_over += over ? 1 : 0;
    }
    if (++in_bucket_ >= stride_) in_bucket_ = 0;
  }
  const std::vector<Bucket>& buckets() const noexcept { return buckets_; }
  // The buckets gathered into `columns` equal spans of [t_lo, t_hi] (a column without ticks has
  // t0 > t1); each bucket goes whole to the column of its midpoint.
  std::vector<Bucket> columns(std::size_t columns, double t_lo, double t_hi) const;

 private:
  void merge_pairs();
  void start(double t, double v, double requested, const Eigen::Vector3d& a,
             const std::array<double, 3>& jerk, bool over, bool gap_before);

  std::size_t capacity_;
  std::vector<Bucket> buckets_;
  std::size_t stride_ = 1;     // ticks per bucket
  std::size_t in_bucket_ = 0;  // ticks in the last bucket
};

// Widens `into` by `b` (times, extremes, counts).
void widen(Bucket& into, const Bucket& b);

}  // namespace steadyfeed::cli
