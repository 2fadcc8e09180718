#pragma once
// Brent's method for the maximum of a function of one variable in a bracket: parabolic steps
// through the three best points, golden-section steps where a parabola would not shrink the
// bracket enough. The peak search of the blend samples (path_samples.hpp) runs it; it knows
// nothing of paths. Planning time, allocation-free.

#include <cmath>

namespace steadyfeed {

namespace detail {

// A point (u, f(u)) of a function being maximised.
struct Probe {
  double u = 0;  // [-]
  double f = 0;  // value at u
};

// Most precise u the peak search aims for: 1e-7 of a blend's parameter range [-].
constexpr double refine_tolerance = 1e-7;

// The u of the maximum of f in [left.u, right.u], where mid is interior and f(mid) is at least
// f(left) and f(right): Brent's method (parabolic steps through the three best points, a
// golden-section step whenever a parabola would not shrink the bracket enough), with at most
// `max_evaluations` calls of f. It stops once u is known to refine_tolerance; a smooth peak
// takes a handful of calls where golden section alone needs 24 for the same bracket.
template <typename F>
double refine_maximum(const F& f, Probe left, Probe mid, Probe right, int max_evaluations) {
  constexpr double golden = 0.3819660112501051;  // (3 - sqrt 5) / 2
  double a = left.u, b = right.u;
  // x best so far, w second best, v the one before; the grid gives all three to start with.
  Probe x = mid, w = left.f >= right.f ? left : right, v = left.f >= right.f ? right : left;
  double step = 0, previous = b - a;  // the last step and the one before it
  for (int k = 0; k < max_evaluations; ++k) {
    const double m = 0.5 * (a + b);
    const double tol = refine_tolerance + 1e-12 * std::fabs(x.u);
    if (std::fabs(x.u - m) <= 2 * tol - 0.5 * (b - a)) break;
    bool parabolic = false;
    if (std::fabs(previous) > tol) {
      // Vertex of the parabola through x, w, v, at x + p / q with q >= 0 (the vertex does not
      // depend on whether f or -f is fitted).
      const double r = (x.u - w.u) * (x.f - v.f);
      double q = (x.u - v.u) * (x.f - w.f);
      double p = (x.u - v.u) * q - (x.u - w.u) * r;
      q = 2 * (q - r);
      if (q > 0) p = -p;
      q = std::fabs(q);
      const double older = previous;
      previous = step;
      // Taken when it stays inside the bracket and moves less than half the step before last.
      if (std::fabs(p) < std::fabs(0.5 * q * older) && p > q * (a - x.u) && p < q * (b - x.u)) {
        step = p / q;
        const double to = x.u + step;
        if (to - a < 2 * tol || b - to < 2 * tol) step = m >= x.u ? tol : -tol;
        parabolic = true;
      }
    }
    if (!parabolic) {
      previous = x.u >= m ? a - x.u : b - x.u;
      step = golden * previous;
    }
    Probe p;
    p.u = std::fabs(step) >= tol ? x.u + step : x.u + (step > 0 ? tol : -tol);
    p.f = f(p.u);
    if (p.f >= x.f) {
      (p.u >= x.u ? a : b) = x.u;
      v = w;
      w = x;
      x = p;
    } else {
      (p.u < x.u ? a : b) = p.u;
      if (p.f >= w.f || w.u == x.u) {
        v = w;
        w = p;
      } else if (p.f >= v.f || v.u == x.u || v.u == w.u) {
        v = p;
      }
    }
  }
  return x.u;
}

}  // namespace detail

}  // namespace steadyfeed
