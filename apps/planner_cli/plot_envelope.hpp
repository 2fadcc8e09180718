#pragma once
// The time series of a plot as min/max buckets: every tick lands in one bucket (kept open in two
// small arrays while it fills), and when the buckets fill, neighbours merge in pairs, so the
// extremes of every tick survive at any length (the envelope a waveform viewer draws) in bounded
// memory.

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
      // New extremes are rare: compare-and-branch updates store almost nothing (packed min/max
      // over arrays built from these scalars stalled on store forwarding, twice as slow).
      lift(open_lo_[0], open_hi_[0], a(0));
      lift(open_lo_[1], open_hi_[1], a(1));
      lift(open_lo_[2], open_hi_[2], a(2));
      lift(open_lo_[3], open_hi_[3], v);
      raise(open_hi_[4], requested);
      raise(open_hi_[5], jerk[0]);
      raise(open_hi_[6], jerk[1]);
      raise(open_hi_[7], jerk[2]);
      open_t1_ = t;
      open_over_ += over ? 1 : 0;
    }
    if (++in_bucket_ >= stride_) in_bucket_ = 0;
  }
  // Closes the open bucket; call after the last tick, before buckets() and columns().
  void finish();
  const std::vector<Bucket>& buckets() const noexcept { return buckets_; }
  // The buckets gathered into `columns` equal spans of [t_lo, t_hi] (a column without ticks has
  // t0 > t1); each bucket goes whole to the column of its midpoint.
  std::vector<Bucket> columns(std::size_t columns, double t_lo, double t_hi) const;

 private:
  void merge_pairs();
  void start(double t, double v, double requested, const Eigen::Vector3d& a,
             const std::array<double, 3>& jerk, bool over, bool gap_before);
  // Appends the open bucket to buckets_.
  void close();
  // Widens [lo, hi] to x; raises hi to x.
  static void lift(double& lo, double& hi, double x) {
    if (x < lo) lo = x;
    if (x > hi) hi = x;
  }
  static void raise(double& hi, double x) {
    if (x > hi) hi = x;
  }

  // The bucket being filled: minima of qdd_1..3 and v, maxima of qdd_1..3, v, requested and
  // jerk_1..3.
  double open_lo_[4] = {};
  double open_hi_[8] = {};
  double open_t0_ = 0, open_t1_ = 0;  // [s]
  std::uint64_t open_over_ = 0;       // [count]
  bool open_gap_ = false, has_open_ = false;

  std::size_t capacity_;
  std::vector<Bucket> buckets_;
  std::size_t stride_ = 1;     // ticks per bucket
  std::size_t in_bucket_ = 0;  // ticks in the last bucket
};

// Widens `into` by `b` (times, extremes, counts).
void widen(Bucket& into, const Bucket& b);

}  // namespace steadyfeed::cli
