#pragma once
// Independent reference computations for tests: written without the library's own algorithms
// (explicit Bernstein sums, adaptive Simpson in long double) so that they can catch its errors.

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

namespace steadyfeed::test {

// Binomial coefficient n choose k as long double.
inline long double binomial(int n, int k) {
  long double r = 1;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

// Bernstein basis B_{i,n}(u).
inline long double bernstein(int n, int i, long double u) {
  return binomial(n, i) * std::pow(u, i) * std::pow(1 - u, n - i);
}

// Points of a curve as a list of long double vectors.
using RefPoint = std::vector<long double>;
using RefPolygon = std::vector<RefPoint>;

// Polynomial Bezier point by the explicit Bernstein sum.
inline RefPoint bezier_point(const RefPolygon& p, long double u) {
  const int n = static_cast<int>(p.size()) - 1;
  RefPoint r(p[0].size(), 0);
  for (int i = 0; i <= n; ++i)
    for (std::size_t d = 0; d < r.size(); ++d) r[d] += bernstein(n, i, u) * p[i][d];
  return r;
}

// Rational Bezier point by explicit sums.
inline RefPoint rational_point(const RefPolygon& p, const std::vector<long double>& w,
                               long double u) {
  const int n = static_cast<int>(p.size()) - 1;
  RefPoint r(p[0].size(), 0);
  long double den = 0;
  for (int i = 0; i <= n; ++i) {
    const long double b = bernstein(n, i, u) * w[i];
    den += b;
    for (std::size_t d = 0; d < r.size(); ++d) r[d] += b * p[i][d];
  }
  for (auto& x : r) x /= den;
  return r;
}

// Euclidean norm.
inline long double norm(const RefPoint& v) {
  long double s = 0;
  for (auto x : v) s += x * x;
  return std::sqrt(s);
}

// Adaptive Simpson integration to an absolute tolerance, in long double.
inline long double adaptive_simpson(const std::function<long double(long double)>& f, long double a,
                                    long double b, long double tol, int depth = 50) {
  struct Step {
    static long double run(const std::function<long double(long double)>& f, long double a,
                           long double b, long double fa, long double fm, long double fb,
                           long double whole, long double tol, int depth) {
      const long double m = (a + b) / 2, lm = (a + m) / 2, rm = (m + b) / 2;
      const long double flm = f(lm), frm = f(rm);
      const long double left = (m - a) / 6 * (fa + 4 * flm + fm);
      const long double right = (b - m) / 6 * (fm + 4 * frm + fb);
      if (depth <= 0 || std::fabs(left + right - whole) <= 15 * tol)
        return left + right + (left + right - whole) / 15;
      return run(f, a, m, fa, flm, fm, left, tol / 2, depth - 1) +
             run(f, m, b, fm, frm, fb, right, tol / 2, depth - 1);
    }
  };
  const long double fa = f(a), fb = f(b), fm = f((a + b) / 2);
  const long double whole = (b - a) / 6 * (fa + 4 * fm + fb);
  return Step::run(f, a, b, fa, fm, fb, whole, tol, depth);
}

// Speed of a polynomial Bezier from the explicit hodograph (degree n-1 Bernstein sum).
inline long double bezier_speed(const RefPolygon& p, long double u) {
  const int n = static_cast<int>(p.size()) - 1;
  RefPoint d(p[0].size(), 0);
  for (int i = 0; i < n; ++i)
    for (std::size_t k = 0; k < d.size(); ++k)
      d[k] += n * bernstein(n - 1, i, u) * (p[i + 1][k] - p[i][k]);
  return norm(d);
}

// Integral of a speed function with a tolerance relative to a coarse estimate of the total,
// so that the requested accuracy is attainable in long double.
inline long double integrate_speed(const std::function<long double(long double)>& speed,
                                   long double a, long double b) {
  long double coarse = 0;
  for (int i = 0; i < 64; ++i) coarse += speed(a + (b - a) * (i + 0.5L) / 64) * (b - a) / 64;
  if (coarse == 0) return 0;
  return adaptive_simpson(speed, a, b, coarse * 1e-16L, 40);
}

// Arc length of a polynomial Bezier from 0 to u, to about 1e-15 relative.
inline long double bezier_length(const RefPolygon& p, long double u) {
  return integrate_speed([&](long double t) { return bezier_speed(p, t); }, 0, u);
}

// Speed of a rational Bezier from explicit sums: R' = (N' D - N D') / D^2.
inline long double rational_speed(const RefPolygon& p, const std::vector<long double>& w,
                                  long double u) {
  const int n = static_cast<int>(p.size()) - 1;
  const std::size_t dim = p[0].size();
  RefPoint num(dim, 0), dnum(dim, 0);
  long double den = 0, dden = 0;
  for (int i = 0; i <= n; ++i) {
    const long double b = bernstein(n, i, u) * w[i];
    // d/du of B_{i,n} = n (B_{i-1,n-1} - B_{i,n-1}).
    const long double db =
        n * ((i > 0 ? bernstein(n - 1, i - 1, u) : 0) - (i < n ? bernstein(n - 1, i, u) : 0)) *
        w[i];
    den += b;
    dden += db;
    for (std::size_t k = 0; k < dim; ++k) {
      num[k] += b * p[i][k];
      dnum[k] += db * p[i][k];
    }
  }
  RefPoint d(dim);
  for (std::size_t k = 0; k < dim; ++k) d[k] = (dnum[k] * den - num[k] * dden) / (den * den);
  return norm(d);
}

// Arc length of a rational Bezier from 0 to u, to about 1e-15 relative.
inline long double rational_length(const RefPolygon& p, const std::vector<long double>& w,
                                   long double u) {
  return integrate_speed([&](long double t) { return rational_speed(p, w, t); }, 0, u);
}

// Converts Eigen control points (columns) to the reference form.
template <typename Matrix>
RefPolygon to_ref(const Matrix& m) {
  RefPolygon r(m.cols(), RefPoint(m.rows()));
  for (int j = 0; j < m.cols(); ++j)
    for (int i = 0; i < m.rows(); ++i) r[j][i] = static_cast<long double>(m(i, j));
  return r;
}

}  // namespace steadyfeed::test
