#pragma once
// Arc length of a curve whose speed varies too sharply for one fixed rule (rational blends with
// large weights, near-cusp curves): the parameter range is split adaptively, once, into at most
// `Capacity` panels that each meet the 16-point rule's accuracy; afterwards s(u) costs one
// binary search and one 16-point rule, whatever the curve.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "steadyfeed/core/gauss_legendre.hpp"

namespace steadyfeed {

template <typename Scalar = double, int Capacity = 128>
class ArcLengthTable {
 public:
  // Accuracy the panels are refined to, relative to the curve's total length [-]. A panel whose
  // error estimate is at the rounding level of its own length is not split further.
  static constexpr double relative_tolerance = 1e-14;
  // Panels the range starts with before adaptive splitting.
  static constexpr int initial_panels = 4;

  // An empty table (length 0).
  ArcLengthTable() noexcept = default;

  // Builds the table for `curve` (any type with speed(u)). noexcept and allocation-free, at most
  // Capacity * 48 speed evaluations; called at planning time, not per tick.
  template <typename Curve>
  explicit ArcLengthTable(const Curve& curve) noexcept {
    auto panel_length = [&](Scalar a, Scalar b) {
      return gauss_legendre<16, Scalar>([&](Scalar u) { return curve.speed(u); }, a, b);
    };
    count_ = initial_panels;
    std::array<Scalar, Capacity> error{};
    for (int i = 0; i <= initial_panels; ++i) start_[i] = Scalar(i) / Scalar(initial_panels);
    for (int i = 0; i < initial_panels; ++i) {
      length_[i] = panel_length(start_[i], start_[i + 1]);
      error[i] = refinement_error(panel_length, start_[i], start_[i + 1], length_[i]);
    }
    const Scalar rounding = Scalar(16) * std::numeric_limits<Scalar>::epsilon();
    while (count_ < Capacity) {
      Scalar total = 0;
      int worst = 0;
      for (int i = 0; i < count_; ++i) total += length_[i];
      const Scalar wanted = std::max(Scalar(relative_tolerance) * total, rounding * total);
      // Only errors above both the target and the panel's own rounding level count.
      for (int i = 0; i < count_; ++i) {
        const Scalar excess = error[i] - std::max(wanted, rounding * length_[i]);
        if (excess > error[worst] - std::max(wanted, rounding * length_[worst])) worst = i;
      }
      if (error[worst] <= std::max(wanted, rounding * length_[worst])) break;
      // Split the worst panel in two, shifting the panels after it.
      for (int i = count_; i > worst; --i) {
        start_[i + 1] = start_[i];
        length_[i] = length_[i - 1];
        error[i] = error[i - 1];
      }
      const Scalar a = start_[worst], b = start_[worst + 2], m = (a + b) / Scalar(2);
      start_[worst + 1] = m;
      length_[worst] = panel_length(a, m);
      length_[worst + 1] = panel_length(m, b);
      error[worst] = refinement_error(panel_length, a, m, length_[worst]);
      error[worst + 1] = refinement_error(panel_length, m, b, length_[worst + 1]);
      ++count_;
    }
    cumulative_[0] = 0;
    for (int i = 0; i < count_; ++i) cumulative_[i + 1] = cumulative_[i] + length_[i];
  }

  // Total length [mm].
  Scalar total() const noexcept { return cumulative_[count_]; }
  // Number of panels used.
  int panels() const noexcept { return count_; }

  // Arc length from 0 to u [mm] for the same curve the table was built for.
  template <typename Curve>
  Scalar at(const Curve& curve, Scalar u) const noexcept {
    if (!(u > Scalar(0))) return 0;
    if (u >= Scalar(1)) return total();
    const int i = panel_of(u);
    return cumulative_[i] +
           gauss_legendre<16, Scalar>([&](Scalar t) { return curve.speed(t); }, start_[i], u);
  }

  // Index of the panel containing u in [0, 1).
  int panel_of(Scalar u) const noexcept {
    int lo = 0, hi = count_;  // start_[lo] <= u < start_[hi]
    while (hi - lo > 1) {
      const int mid = (lo + hi) / 2;
      if (start_[mid] <= u)
        lo = mid;
      else
        hi = mid;
    }
    return lo;
  }

 private:
  // Difference between one rule over [a, b] and the rule over its two halves.
  template <typename F>
  static Scalar refinement_error(const F& panel_length, Scalar a, Scalar b, Scalar whole) noexcept {
    const Scalar m = (a + b) / Scalar(2);
    const Scalar e = std::fabs(panel_length(a, m) + panel_length(m, b) - whole);
    return std::isfinite(e) ? e : Scalar(0);
  }

  int count_ = 0;
  std::array<Scalar, Capacity + 1> start_{};       // panel starts in u, start_[count_] = 1
  std::array<Scalar, Capacity> length_{};          // panel lengths [mm]
  std::array<Scalar, Capacity + 1> cumulative_{};  // arc length at each panel start [mm]
};

}  // namespace steadyfeed
