#pragma once
// u(s) of a flat quadratic blend as one polynomial in s, evaluated per tick: the exact stepper
// finds u from s with a fixed handful of multiply-adds instead of an arc-length solve (which
// costs an asinh or a Gauss rule per Newton step and chains each tick onto the previous one).
// The polynomial is fitted at planning time by ArcLengthInverseFitter
// (arc_length_inverse_fit.hpp), which explains which blends get one.

#include <algorithm>
#include <array>
#include <cstddef>

#include <Eigen/Core>

namespace steadyfeed {

template <typename Scalar>
class ArcLengthInverseFitter;

// The inverse u(s) of one blend's arc length on [0, length], as a polynomial with at most
// max_terms coefficients, or nothing (valid() false) when no such polynomial meets the
// tolerance. Evaluation is noexcept, allocation-free and costs the same for every s.
template <typename Scalar = double>
class ArcLengthInverse {
 public:
  // Most polynomial terms a fit may use; a general fit's evaluation always costs this many, an
  // odd fit's half as many in two vector lanes (u and du/ds together).
  static constexpr int max_terms = 16;
  // Largest allowed |s(u(s)) - s| at the check points, in units of eps * max(length, 1 mm).
  static constexpr int tolerance_eps = 32;
  // Largest |du/ds |b'| - 1| of with_rate() at the blend's ends for has_rate() [-]: a tangent
  // b' du/ds within 4e-12 of unit length. Not scaled by the scalar's eps: a float fit's rate is
  // off by 1e-5 or more, far worse than float's own 1 / sqrt, so float fits never have one.
  static constexpr double rate_tolerance = 4e-12;

  // No fit.
  ArcLengthInverse() noexcept = default;

  // True when a fit was made and met the tolerance.
  bool valid() const noexcept { return terms_ > 0; }
  // True when with_rate()'s du/ds met rate_tolerance at both ends, so that a tick may take it
  // for 1 / |b'(u)| (never for float fits; for double, every odd fit seen and most general ones).
  bool has_rate() const noexcept { return has_rate_; }
  // 2 / the fitted length [1/mm]: maps s in [0, length] to [-1, 1] (0 without a fit).
  Scalar scale() const noexcept { return scale_; }
  // Number of polynomial terms used (0 without a fit).
  int terms() const noexcept { return terms_; }
  // True when the fit took the legs as equal and solved half its nodes.
  bool symmetric() const noexcept { return symmetric_; }
  // True for a fit of at most max_terms / 2 terms stored beside its rate's coefficients, so that
  // u and du/ds come from one two-lane pass (the G2 blend's pieces).
  bool paired() const noexcept { return paired_; }

  // u [-] at arc length s [mm] from the blend's start, clamped to [0, 1].
  Scalar operator()(Scalar s) const noexcept {
    const Scalar u = evaluate(s * scale_ - Scalar(1));
    return std::min(std::max(u, Scalar(0)), Scalar(1));
  }

  // u and its rate at one arc length.
  struct Rate {
    Scalar u = 0;      // parameter, clamped to [0, 1] [-]
    Scalar du_ds = 0;  // the polynomial's derivative: 1 / |b'(u)| where has_rate() [1/mm]
  };
  // u [-] and du/ds [1/mm] at arc length s [mm]: the rate is what makes a tick's tangent
  // b' du/ds without a square root or a division. Same cost as operator() for an odd fit.
  Rate with_rate(Scalar s) const noexcept {
    const Scalar x = s * scale_ - Scalar(1);
    Rate r;
    if (symmetric_) {
      const auto both = odd_and_rate(x);
      r.u = both[0];
      r.du_ds = both[1];
    } else if (paired_) {
      const auto both = paired_and_rate(x);
      r.u = both[0];
      r.du_ds = both[1];
    } else {
      r.u = evaluate(x);
      r.du_ds = derivative(x) * scale_;
    }
    r.u = std::min(std::max(r.u, Scalar(0)), Scalar(1));
    return r;
  }

  // A paired() fit's u [-], clamped to [0, 1], and du/ds [1/mm] (0 unless has_rate()) at
  // x = s scale() - 1 in [-1, 1], for a caller that has x already (a G2 blend's piece pick).
  Rate paired_rate(Scalar x) const noexcept {
    const auto both = paired_and_rate(x);
    return {std::min(std::max(both[0], Scalar(0)), Scalar(1)), has_rate_ ? both[1] : Scalar(0)};
  }

 private:
  friend class ArcLengthInverseFitter<Scalar>;

  // The polynomial at x in [-1, 1], by Estrin's scheme over all its coefficients (unused ones
  // are zero; an odd fit's eight with its rate's) so that the cost is fixed and the dependency
  // chain short.
  Scalar evaluate(Scalar x) const noexcept {
    static_assert(max_terms == 16, "evaluate() is written out for 16 terms");
    if (symmetric_) return odd_and_rate(x)[0];
    if (paired_) return paired_and_rate(x)[0];
    const Scalar x2 = x * x, x4 = x2 * x2, x8 = x4 * x4;
    const auto& c = coef_;
    const Scalar p01 = c[0] + c[1] * x, p23 = c[2] + c[3] * x, p45 = c[4] + c[5] * x,
                 p67 = c[6] + c[7] * x, p89 = c[8] + c[9] * x, pab = c[10] + c[11] * x,
                 pcd = c[12] + c[13] * x, pef = c[14] + c[15] * x;
    const Scalar q0 = p01 + p23 * x2, q1 = p45 + p67 * x2, q2 = p89 + pab * x2, q3 = pcd + pef * x2;
    return (q0 + q1 * x4) + (q2 + q3 * x4) * x8;
  }

  // d/dx of the general fit's polynomial, (k + 1) c_(k+1) formed on the fly: in double a
  // general fit is rare (only blends not made by the builder), and a float fit's rate is not
  // used by the stepper.
  Scalar derivative(Scalar x) const noexcept {
    const Scalar x2 = x * x, x4 = x2 * x2, x8 = x4 * x4;
    const auto& c = coef_;
    const auto d = [&c](int k) { return Scalar(k + 1) * c[static_cast<std::size_t>(k + 1)]; };
    const Scalar p01 = d(0) + d(1) * x, p23 = d(2) + d(3) * x, p45 = d(4) + d(5) * x,
                 p67 = d(6) + d(7) * x, p89 = d(8) + d(9) * x, pab = d(10) + d(11) * x,
                 pcd = d(12) + d(13) * x, pe = d(14);
    const Scalar q0 = p01 + p23 * x2, q1 = p45 + p67 * x2, q2 = p89 + pab * x2, q3 = pcd + pe * x2;
    return (q0 + q1 * x4) + (q2 + q3 * x4) * x8;
  }

  // An odd fit's u and du/ds at x: both are sums over x^(2m), m < 8, so they go side by side
  // in the two lanes of one Estrin scheme (one vector register each step with SSE2).
  Eigen::Array<Scalar, 2, 1> odd_and_rate(Scalar x) const noexcept {
    using Pair = Eigen::Array<Scalar, 2, 1>;
    const auto c = [this](int m) { return Eigen::Map<const Pair>(coef_.data() + 2 * m); };
    const Scalar y = x * x, y2 = y * y, y4 = y2 * y2;
    const Pair p01 = c(0) + c(1) * y, p23 = c(2) + c(3) * y, p45 = c(4) + c(5) * y,
               p67 = c(6) + c(7) * y;
    const Pair sums = (p01 + p23 * y2) + (p45 + p67 * y2) * y4;
    return Pair(Scalar(0.5) + x * sums[0], sums[1]);
  }

  // A paired fit's u and du/ds at x: pairs (c_k, r_k), k < max_terms / 2, with u = sum c_k x^k
  // and du/ds = sum r_k x^k, in the two lanes of one Estrin scheme: the odd fit's cost for a
  // polynomial of no symmetry.
  Eigen::Array<Scalar, 2, 1> paired_and_rate(Scalar x) const noexcept {
    using Pair = Eigen::Array<Scalar, 2, 1>;
    const auto c = [this](int k) { return Eigen::Map<const Pair>(coef_.data() + 2 * k); };
    const Scalar x2 = x * x, x4 = x2 * x2;
    const Pair p01 = c(0) + c(1) * x, p23 = c(2) + c(3) * x, p45 = c(4) + c(5) * x,
               p67 = c(6) + c(7) * x;
    return (p01 + p23 * x2) + (p45 + p67 * x2) * x4;
  }

  // General fit: monomial coefficients in x = s scale - 1 [-]. Odd fit: pairs (a_m, r_m) with
  // u - 1/2 = x sum a_m x^(2m) [-] and du/ds = sum r_m x^(2m) [1/mm]. Paired fit: pairs
  // (c_k, r_k) with u = sum c_k x^k [-] and du/ds = sum r_k x^k [1/mm].
  std::array<Scalar, max_terms> coef_{};
  Scalar scale_ = 0;        // 2 / length [1/mm]
  int terms_ = 0;           // terms used; 0 = no fit
  bool symmetric_ = false;  // fitted as an odd polynomial about u = 1/2
  bool has_rate_ = false;   // du/ds met rate_tolerance at both ends
  bool paired_ = false;     // at most max_terms / 2 terms, beside the rate's
};

}  // namespace steadyfeed
