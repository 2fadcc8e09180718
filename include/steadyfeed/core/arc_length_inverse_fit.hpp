#pragma once
// The planning-time fitter of ArcLengthInverse (arc_length_inverse.hpp): u(s) of a flat
// quadratic blend as one polynomial in s, by Chebyshev interpolation, verified against the arc
// length. Allocation-free and without exceptions, so that BasicPath::append() may call it; its
// tables are made once, on first use.
//
// Why it works only for flat blends: u(s) inherits the square-root branch points of the
// speed |b'(u)| = 2 sqrt(a (u - u0)^2 + m) at u0 +- i sqrt(m / a). Chebyshev interpolation with
// n terms converges like rho^(-n), rho the Bernstein ellipse through the nearest branch point,
// so a corner turning less than about 25 degrees reaches rounding with 16 terms and a sharper
// one would need far more. Sharp blends keep the Newton solve (BasicPath::parameter_at).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include <Eigen/Core>

#include "steadyfeed/core/arc_length_inverse.hpp"
#include "steadyfeed/core/bezier.hpp"

namespace steadyfeed {

// Fits ArcLengthInverse<Scalar> to one blend:
//
//   const auto inverse = ArcLengthInverseFitter<double>::fit(curve, arc(1.0), arc);
//   if (inverse.valid()) use(inverse(s));
template <typename Scalar = double>
class ArcLengthInverseFitter {
 public:
  using Inverse = ArcLengthInverse<Scalar>;
  static constexpr int max_terms = Inverse::max_terms;
  // Newton steps a fit may take per node before it gives up.
  static constexpr int max_newton_steps = 10;

  // Fits u(s) for the quadratic Bezier `curve` (any translation) of total arc length `length`
  // = arc(1) [mm], with `arc(u)` its arc length from 0 to u [mm]; no fit (valid() false) when
  // none meets the tolerance. The nodes come from the speed alone (a square root each): the
  // speed's interpolant is integrated into a polynomial s(u), which is inverted at the nodes by
  // Newton; the result is checked at both ends and inside. A blend with equal legs (every one
  // the path builder makes in double) has a speed even about u = 1/2, so only half its nodes are
  // solved and u - 1/2 is fitted as an odd polynomial.
  // Planning time, 10 terms (callgrind): about 2 200 instructions with equal legs, 3 400 without.
  template <typename Arc>
  static Inverse fit(const QuadraticBezier<3, Scalar>& curve, Scalar length, const Arc& arc) {
    Inverse out;
    if (!(length > Scalar(0)) || !std::isfinite(static_cast<double>(length))) return out;
    const int terms = terms_needed(curve);
    if (terms > max_terms) return out;
    out.scale_ = Scalar(2) / length;
    const Legs legs = legs_of(curve);
    const bool symmetric = equal_legs(legs);
    // Nodes solved: all, or the positive half (x_j > 0 for j < terms / 2) and the middle one.
    const int solved = symmetric ? terms / 2 : terms;
    const Work s_poly = arc_length_polynomial(legs, terms, symmetric, solved);
    // u at the Chebyshev points x_j of s = (x + 1) length / 2: Newton on the s polynomial from
    // t = x_j, which converges from there because s(t) is monotone and convex or concave
    // (the speed varies by no more than the ratio of the blend's legs).
    Work t{};
    const bool converged = symmetric ? solve_nodes<true>(s_poly, terms, solved, length, t)
                                     : solve_nodes<false>(s_poly, terms, solved, length, t);
    if (!converged) return out;  // leave this blend to the path's Newton solve
    out.symmetric_ = symmetric;
    store_coefficients(t, terms, solved, out);
    if (!meets_tolerance(legs, length, arc, out)) return Inverse{};
    out.terms_ = terms;
    return out;
  }

  // Terms a fit to rounding needs for `curve`, from the Bernstein ellipse through the nearest
  // branch point of its speed (max_terms + 1 when more than max_terms would be needed).
  static int terms_needed(const QuadraticBezier<3, Scalar>& curve) noexcept {
    const Legs legs = legs_of(curve);
    const Eigen::Vector3d &a_vec = legs.in, &b_vec = legs.bend;
    const double a = b_vec.squaredNorm(), c = a_vec.squaredNorm();
    if (!(c > 0)) return max_terms + 1;
    if (!(a > 0)) return 3;  // constant speed: u(s) is linear
    const double u0 = -a_vec.dot(b_vec) / a;
    const double q = std::sqrt((a_vec + u0 * b_vec).squaredNorm() / a);
    // Branch point z mapped to x in [-1, 1]. The Bernstein ellipse through it has foci -1 and 1,
    // so its semi-major axis is (|z - 1| + |z + 1|) / 2 and rho = axis + sqrt(axis^2 - 1), the
    // same as |z + sqrt(z - 1) sqrt(z + 1)| without complex square roots.
    const double zx = 2 * u0 - 1, zy2 = 4 * q * q;
    const double axis =
        (std::sqrt((zx - 1) * (zx - 1) + zy2) + std::sqrt((zx + 1) * (zx + 1) + zy2)) / 2;
    const double rho = axis + std::sqrt(std::max(axis * axis - 1, 0.0));
    if (!(rho > 1.0)) return max_terms + 1;
    // -log(tolerance_eps eps): eps = 2^(1 - digits) and tolerance_eps = 32 = 2^5.
    constexpr double rounding = (std::numeric_limits<Scalar>::digits - 6) * 0.69314718055994531;
    static_assert(Inverse::tolerance_eps == 32, "rounding assumes tolerance_eps = 2^5");
    const double n = std::ceil(rounding / std::log(rho)) + 1;
    if (!(n <= max_terms)) return max_terms + 1;
    return std::max(3, static_cast<int>(n));
  }

  // Fits u(s) on one piece of a blend, s in [0, length] from the piece's start [mm], from
  // `u_at(s)`, the blend's parameter there (a Newton solve: planning time), and checks it with
  // `arc(u)`, the arc length from the piece's start to u [mm], at points between the nodes and
  // at both ends, and its rate with `speed(u)` = |b'(u)| [mm]: the fewest of 8, 10, ..,
  // max_terms terms that meet the tolerance, or no fit (valid() false). For curves whose u(s)
  // needs more terms than max_terms in one piece.
  template <typename Solve, typename Arc, typename Speed>
  static Inverse fit_piece(Scalar length, const Solve& u_at, const Arc& arc, const Speed& speed) {
    if (!(length > Scalar(0)) || !std::isfinite(static_cast<double>(length))) return Inverse{};
    for (int terms = 8; terms <= max_terms; terms += 2) {
      Inverse out;
      out.scale_ = Scalar(2) / length;
      const Work coef = piece_coefficients(length, u_at, terms);
      for (int i = 0; i < max_terms; ++i) out.coef_[i] = static_cast<Scalar>(coef[i]);
      if (!piece_meets_tolerance(length, arc, speed, out)) continue;
      out.terms_ = terms;
      return out;
    }
    return Inverse{};
  }

  // fit_piece() with max_terms / 2 terms stored beside the coefficients of its rate du/ds
  // (paired()), so that a tick gets both from one two-lane pass; no fit where that many terms
  // miss the tolerance (the caller then takes shorter pieces). Checked as fit_piece()'s.
  template <typename Solve, typename Arc, typename Speed>
  static Inverse fit_piece_paired(Scalar length, const Solve& u_at, const Arc& arc,
                                  const Speed& speed) {
    if (!(length > Scalar(0)) || !std::isfinite(static_cast<double>(length))) return Inverse{};
    constexpr int terms = max_terms / 2;
    Inverse out;
    out.scale_ = Scalar(2) / length;
    out.paired_ = true;
    const Work coef = piece_coefficients(length, u_at, terms);
    // u = sum c_k x^k and du/ds = scale du/dx = sum (k + 1) c_(k+1) scale x^k, side by side.
    const double scale = static_cast<double>(out.scale_);
    for (int k = 0; k < terms; ++k) {
      out.coef_[2 * k] = static_cast<Scalar>(coef[k]);
      out.coef_[2 * k + 1] = static_cast<Scalar>((k + 1) * coef[k + 1] * scale);
    }
    if (!piece_meets_tolerance(length, arc, speed, out, 2 * terms)) return Inverse{};
    out.terms_ = terms;
    return out;
  }

 private:
  // fit_piece()'s check: |arc(u(s)) - s| at the checks + 1 arc lengths
  // (1 - cos(pi k / checks)) length / 2, clustered towards the piece's ends (where the
  // interpolation error is largest), ends included; with checks = 2 n for an n-term fit they are
  // the extrema of T_n, where its error peaks, and the points halfway between them in angle.
  // Sets has_rate_ where du/ds |b'| is within rate_tolerance of 1 at both ends.
  template <typename Arc, typename Speed>
  static bool piece_meets_tolerance(Scalar length, const Arc& arc, const Speed& speed, Inverse& out,
                                    int checks = 2 * max_terms + 1) {
    const Scalar tolerance = Scalar(Inverse::tolerance_eps) *
                             std::numeric_limits<Scalar>::epsilon() * std::max(length, Scalar(1));
    const double pi = std::acos(-1.0);
    for (int k = 0; k <= checks; ++k) {
      const Scalar s = static_cast<Scalar>((1 - std::cos(pi * k / checks)) / 2) * length;
      if (!(std::fabs(arc(out(s)) - s) <= tolerance)) return false;
    }
    bool rate_ok = true;
    for (const Scalar s : {Scalar(0), length}) {
      const auto r = out.with_rate(s);
      const double rate = static_cast<double>(r.du_ds) * static_cast<double>(speed(r.u));
      rate_ok = rate_ok && std::fabs(rate - 1) <= Inverse::rate_tolerance;
    }
    out.has_rate_ = rate_ok;
    return true;
  }

  // Planning-time scratch: coefficients or samples, with room for the s(t) polynomial.
  using Work = std::array<double, max_terms + 1>;

  // Monomial coefficients in x in [-1, 1] of the `terms`-point interpolant of u(s) on a piece of
  // `length` [mm], from u_at(s) at its Chebyshev points (coefficients past terms are zero).
  template <typename Solve>
  static Work piece_coefficients(Scalar length, const Solve& u_at, int terms) {
    const Work& x = chebyshev_points(terms);
    Work u{};
    for (int j = 0; j < terms; ++j)
      u[j] = static_cast<double>(u_at(static_cast<Scalar>((x[j] + 1) / 2) * length));
    return interpolate(u, terms);
  }

  // The blend's control polygon as double vectors: b'(u) = 2 (in + u bend), b'(1) = 2 out.
  struct Legs {
    Eigen::Vector3d in;    // P1 - P0 [mm]
    Eigen::Vector3d bend;  // P0 - 2 P1 + P2 [mm]
    Eigen::Vector3d out;   // P2 - P1 [mm]
  };
  static Legs legs_of(const QuadraticBezier<3, Scalar>& curve) noexcept {
    Legs legs;
    legs.in = (curve.control_point(1) - curve.control_point(0)).template cast<double>();
    legs.bend =
        (curve.control_point(0) - Scalar(2) * curve.control_point(1) + curve.control_point(2))
            .template cast<double>();
    legs.out = (curve.control_point(2) - curve.control_point(1)).template cast<double>();
    return legs;
  }

  // Legs equal to a few roundings of a unit vector: then the speed at u and 1 - u differs by at
  // most 4 eps relative (at u = 0), a few eps of the arc length, a tenth of the tolerance. The
  // checks of meets_tolerance() cannot tell an odd fit of unequal legs from a good one (legs 135
  // eps apart passed them with errors of 46 eps), so this threshold must stay this tight.
  static bool equal_legs(const Legs& legs) noexcept {
    return equal_leg_lengths(legs.in.squaredNorm(), legs.out.squaredNorm());
  }

  // s(t) for u = (t + 1) / 2, t in [-1, 1], as a polynomial: the speed's interpolant (which
  // converges as fast as u(s), having the same branch points), integrated term by term. With
  // equal legs the speed is sampled at the `solved` positive nodes and the middle one only.
  static Work arc_length_polynomial(const Legs& legs, int terms, bool symmetric, int solved) {
    const Work& x = chebyshev_points(terms);
    Work speed{}, s_poly{};
    const int speeds = symmetric ? solved + terms % 2 : terms;  // with the middle x = 0
    for (int j = 0; j < speeds; ++j) speed[j] = 2 * (legs.in + (x[j] + 1) / 2 * legs.bend).norm();
    const Work speed_poly =
        symmetric ? interpolate_half(speed, terms, Parity::even) : interpolate(speed, terms);
    // 1 / (2 (k + 1)), so that the integration below multiplies instead of dividing.
    static constexpr auto half_reciprocals = [] {
      std::array<double, max_terms> r{};
      for (int k = 0; k < max_terms; ++k) r[static_cast<std::size_t>(k)] = 1.0 / (2.0 * (k + 1));
      return r;
    }();
    for (int k = 0; k < terms; ++k) {
      // (1/2) integral from -1 to t of t^k = (t^(k+1) - (-1)^(k+1)) / (2 (k + 1)).
      const double term = speed_poly[k] * half_reciprocals[static_cast<std::size_t>(k)];
      s_poly[k + 1] = term;
      s_poly[0] -= (k % 2 == 0) ? -term : term;
    }
    return s_poly;
  }

  // The polynomial through the node parameters t_j, written into `out`, whose scale_ and
  // symmetric_ are set.
  static void store_coefficients(const Work& t, int terms, int solved, Inverse& out) {
    if (out.symmetric_) {
      // u - 1/2 = t / 2 is odd in x (the middle node, if any, has t = 0): its odd powers
      // x^(2m + 1) are kept, the 1/2 is a constant of evaluate(), and beside each the rate's
      // coefficient of x^(2m): du/ds = scale du/dx = scale sum (2m + 1) a_m x^(2m).
      Work g{};
      for (int j = 0; j < solved; ++j) g[j] = t[j] / 2;
      const Work odd = interpolate_half(g, terms, Parity::odd);
      const double scale = static_cast<double>(out.scale_);
      for (int m = 0; m < max_terms / 2; ++m) {
        out.coef_[2 * m] = static_cast<Scalar>(odd[2 * m + 1]);
        out.coef_[2 * m + 1] = static_cast<Scalar>((2 * m + 1) * odd[2 * m + 1] * scale);
      }
    } else {
      Work u{};
      for (int j = 0; j < terms; ++j) u[j] = (t[j] + 1) / 2;
      const Work coef = interpolate(u, terms);
      for (int i = 0; i < max_terms; ++i) out.coef_[i] = static_cast<Scalar>(coef[i]);
    }
  }

  // Verifies the fit `out` against the arc length itself and sets its has_rate_; false when it
  // misses the tolerance. The interpolation error is close to a multiple of the first omitted
  // Chebyshev polynomial, largest at the ends x = +-1, which are checked with a point between
  // nodes.
  template <typename Arc>
  static bool meets_tolerance(const Legs& legs, Scalar length, const Arc& arc, Inverse& out) {
    const Scalar tolerance = Scalar(Inverse::tolerance_eps) *
                             std::numeric_limits<Scalar>::epsilon() * std::max(length, Scalar(1));
    // At an end, arc(u) - arc(end) = speed(end) (u - end) + R with |R| <= |B| (u - end)^2, since
    // the speed 2 |A + u B| changes by at most 2 |B| per unit of u: a strict bound on the error,
    // without a quadrature (length must be arc(1) for the far end).
    const double bend = legs.bend.norm();
    const double miss[2] = {static_cast<double>(out.evaluate(Scalar(-1))),
                            static_cast<double>(out.evaluate(Scalar(1))) - 1.0};
    const double end_speed[2] = {2 * std::sqrt(legs.in.squaredNorm()),
                                 2 * std::sqrt(legs.out.squaredNorm())};
    bool rate_ok = true;
    for (int end = 0; end < 2; ++end) {
      const double err = std::fabs(end_speed[end] * miss[end]) + bend * miss[end] * miss[end];
      if (!(err <= static_cast<double>(tolerance))) return false;
      // The rate is checked where a derivative of an interpolant has its largest truncation
      // error, the ends; a fit whose rate misses still serves u (the tick then takes 1 / |b'|).
      const double rate = static_cast<double>(out.with_rate(end == 0 ? Scalar(0) : length).du_ds);
      rate_ok = rate_ok && std::fabs(rate * end_speed[end] - 1) <= Inverse::rate_tolerance;
    }
    const Scalar s_inside = static_cast<Scalar>(0.515) * length;
    if (!(std::fabs(arc(out.evaluate(Scalar(0.03))) - s_inside) <= tolerance)) return false;
    out.has_rate_ = rate_ok;
    return true;
  }

  // Newton for the first `count` of the `terms` Chebyshev points x_j, in as few vector lanes
  // (4, 8, 12 or 16) as hold them; `Odd` when s(t) - s(0) is odd, as for equal legs.
  template <bool Odd>
  static bool solve_nodes(const Work& s_poly, int terms, int count, Scalar length, Work& t) {
    return count <= 4    ? node_parameters<4, Odd>(s_poly, terms, count, length, t)
           : count <= 8  ? node_parameters<8, Odd>(s_poly, terms, count, length, t)
           : count <= 12 ? node_parameters<12, Odd>(s_poly, terms, count, length, t)
                         : node_parameters<16, Odd>(s_poly, terms, count, length, t);
  }

  // Newton on s(t) = length (x_j + 1) / 2 for the first `count` of the `terms` Chebyshev points
  // x_j, all side by side in `Lanes` >= count vector lanes (the lanes past count repeat the last
  // node, so they change neither a root nor the convergence test). With `Odd` the polynomial is
  // s_poly[0] plus odd powers only and is evaluated in t^2, half the multiply-adds. Writes t_j;
  // false if a node has not converged after max_newton_steps.
  template <int Lanes, bool Odd>
  static bool node_parameters(const Work& s_poly, int terms, int count, Scalar length,
                              Work& t_out) {
    // Widths step by four (two SSE2 or one AVX register): four instantiations cover 3 to 16 terms.
    static_assert(Lanes % 4 == 0 && Lanes <= max_terms, "lanes come in fours, at most max_terms");
    if (count > Lanes || count < 1) return false;  // not reached: solve_nodes() picks Lanes
    using Nodes = Eigen::Array<double, Lanes, 1>;
    const Work& x = chebyshev_points(terms);
    Nodes t;
    for (int j = 0; j < Lanes; ++j) t[j] = x[std::min(j, count - 1)];
    const Nodes target = (t + 1) / 2 * static_cast<double>(length);
    for (int iteration = 0; iteration < max_newton_steps; ++iteration) {
      Nodes value, slope;
      if constexpr (Odd) {
        // s = s0 + t p(t^2), s' = p(t^2) + 2 t^2 p'(t^2), p's coefficients s_poly[2m + 1].
        const int top = (terms - 1) / 2;  // the highest odd power 2 top + 1 <= terms
        const Nodes y = t * t;
        Nodes p = Nodes::Constant(s_poly[2 * top + 1]), dp = Nodes::Zero();
        for (int m = top - 1; m >= 0; --m) {
          dp = dp * y + p;
          p = p * y + s_poly[2 * m + 1];
        }
        value = t * p + s_poly[0];
        slope = p + 2 * y * dp;
      } else {
        value = Nodes::Constant(s_poly[terms]);
        slope = Nodes::Zero();
        for (int k = terms - 1; k >= 0; --k) {
          slope = slope * t + value;  // derivative by the same Horner pass
          value = value * t + s_poly[k];
        }
      }
      const Nodes step = (value - target) / slope;
      t -= step;
      // Quadratic convergence: after a step this small the error is far below rounding.
      if (step.abs().maxCoeff() <= 1e-9) {
        for (int j = 0; j < count; ++j) t_out[j] = t[j];
        return true;
      }
    }
    return false;
  }

  // The n Chebyshev points cos(pi (j + 1/2) / n), j < n, tabulated once for every n: exactly
  // mirrored, x_(n-1-j) = -x_j and the middle one 0, so that equal legs give exactly even or odd
  // samples.
  static const Work& chebyshev_points(int n) {
    static const auto table = [] {
      std::array<Work, max_terms + 1> t{};
      const double pi = std::acos(-1.0);
      for (int m = 1; m <= max_terms; ++m)
        for (int j = 0; j < m / 2; ++j) {
          t[m][j] = std::cos(pi * (j + 0.5) / m);
          t[m][m - 1 - j] = -t[m][j];
        }  // t[m][m / 2] = 0 stays for odd m
      return t;
    }();
    return table[n];
  }

  // Every other entry of a Work: the even (or odd) powers or terms alone.
  using Half = std::array<double, max_terms / 2>;

  // Tables of the interpolations, made once: series[n][j][k] = (2 - [k = 0]) T_k(x_j) / n for
  // the n-point rule and chebyshev[k][i] the coefficient of x^i in T_k; and the same with only
  // the entries of one parity, for the samples at the positive points j < n / 2 (and the middle
  // one): series_half[p][n][j][m] = series[n][j][2 m + p], chebyshev_half[k][m] =
  // chebyshev[k][2 m + k mod 2] (T_k has only powers of k's parity).
  struct Tables {
    std::array<std::array<Work, max_terms + 1>, max_terms + 1> series{};  // [n][j][k]
    std::array<Work, max_terms + 1> chebyshev{};                          // [k][i] of T_k
    std::array<std::array<std::array<Half, max_terms / 2 + 1>, max_terms + 1>, 2> series_half{};
    std::array<Half, max_terms + 1> chebyshev_half{};
  };
  static const Tables& interpolation_tables() {
    static const Tables tables = [] {
      Tables t;
      for (int size = 1; size <= max_terms; ++size) {
        const Work& x = chebyshev_points(size);
        for (int j = 0; j < size; ++j) {
          double t0 = 1, t1 = x[j];
          t.series[size][j][0] = 1.0 / size;
          for (int k = 1; k < size; ++k) {
            t.series[size][j][k] = 2.0 * t1 / size;
            const double t2 = 2 * x[j] * t1 - t0;
            t0 = t1;
            t1 = t2;
          }
        }
        for (int parity = 0; parity < 2; ++parity)
          for (int j = 0; j <= size / 2; ++j)
            for (int m = 0; 2 * m + parity < max_terms; ++m)
              t.series_half[parity][size][j][m] = t.series[size][j][2 * m + parity];
      }
      t.chebyshev[0][0] = 1;
      t.chebyshev[1][1] = 1;
      for (int k = 2; k <= max_terms; ++k)
        for (int i = 0; i <= max_terms; ++i)
          t.chebyshev[k][i] = (i > 0 ? 2 * t.chebyshev[k - 1][i - 1] : 0.0) - t.chebyshev[k - 2][i];
      for (int k = 0; k < max_terms; ++k)
        for (int m = 0; 2 * m + k % 2 < max_terms; ++m)
          t.chebyshev_half[k][m] = t.chebyshev[k][2 * m + k % 2];
      return t;
    }();
    return tables;
  }

  // Monomial coefficients of the polynomial through samples f_j at the n Chebyshev points. The
  // samples go to Chebyshev coefficients c_k = 2/n sum_j f_j T_k(x_j) (c_0 halved), entries at
  // most 1, and those to monomials through T_k's coefficients, which grow like 2^k but meet
  // coefficients c_k that fall off faster for any series that has converged.
  static Work interpolate(const Work& f, int n) {
    const Tables& tables = interpolation_tables();
    // The sums run over samples j < n and terms k < n only, each row over all max_terms
    // entries (the fixed row length keeps the accumulators in vector registers). Every product
    // left out or added past n is +0 or -0 (a zero table entry, or cheb[k] = 0 for k >= n), and
    // adding a zero to a sum that started at +0 never changes it, so the result is bit for bit
    // that of the full max_terms x max_terms sums.
    Work cheb{}, mono{};
    const auto& series = tables.series[static_cast<std::size_t>(n)];
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < max_terms; ++k) cheb[k] += series[j][k] * f[j];
    for (int k = n - 1; k >= 0; --k)  // small terms first
      for (int i = 0; i < max_terms; ++i) mono[i] += cheb[k] * tables.chebyshev[k][i];
    return mono;
  }

  // Whether samples are even, f(-x) = f(x), or odd, f(-x) = -f(x).
  enum class Parity { even, odd };

  // interpolate() for samples of the given parity, given at the positive points x_j, j < n / 2,
  // and for even samples also at the middle point x = 0 (index n / 2) when n is odd; an odd
  // function is 0 there. By T_k(-x) = (-1)^k T_k(x) only the c_k of that parity are not zero,
  // each twice its half sum, and they give only powers of that parity: half the rows, a quarter
  // of the products.
  static Work interpolate_half(const Work& f, int n, Parity parity) {
    const Tables& tables = interpolation_tables();
    const int p = parity == Parity::even ? 0 : 1;
    const auto& series =
        tables.series_half[static_cast<std::size_t>(p)][static_cast<std::size_t>(n)];
    // c_(2m + p), and the coefficients of x^(2m + p), in vector registers.
    using Row = Eigen::Array<double, max_terms / 2, 1>;
    const auto row = [](const Half& h) { return Eigen::Map<const Row>(h.data()); };
    Row cheb = Row::Zero(), mono = Row::Zero();
    for (int j = 0; j < n / 2; ++j) cheb += row(series[j]) * (2 * f[j]);
    if (p == 0 && n % 2 == 1) cheb += row(series[n / 2]) * f[n / 2];
    const int top = (n - 1 - p) / 2;  // the highest term k = 2 top + p < n
    for (int m = top; m >= 0; --m)    // small terms first
      mono += cheb[m] * row(tables.chebyshev_half[2 * m + p]);
    Work out{};
    for (int i = 0; i < max_terms / 2; ++i) out[2 * i + p] = mono[i];
    return out;
  }
};

}  // namespace steadyfeed
