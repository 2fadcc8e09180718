#pragma once
// Fixed-node Gauss-Legendre quadrature. Fixed nodes keep the cost of an integral constant, which
// the per-tick arc-length solve relies on.

#include <array>
#include <cstddef>

namespace steadyfeed {

// Nodes and weights on [-1, 1] for N points; only the non-negative half is stored (symmetry).
template <int N>
struct GaussLegendre;

// 4-point rule: exact for polynomials of degree 7.
template <>
struct GaussLegendre<4> {
  static constexpr std::array<double, 2> nodes = {0.861136311594052575224, 0.339981043584856264803};
  static constexpr std::array<double, 2> weights = {0.347854845137453857373,
                                                    0.652145154862546142627};
};

// 8-point rule: exact for polynomials of degree 15.
template <>
struct GaussLegendre<8> {
  static constexpr std::array<double, 4> nodes = {0.960289856497536231684, 0.796666477413626739592,
                                                  0.525532409916328985818, 0.183434642495649804939};
  static constexpr std::array<double, 4> weights = {
      0.101228536290376259153, 0.222381034453374470544, 0.313706645877887287338,
      0.362683783378361982965};
};

// 16-point rule: exact for polynomials of degree 31.
template <>
struct GaussLegendre<16> {
  static constexpr std::array<double, 8> nodes = {
      0.989400934991649932596, 0.944575023073232576078, 0.86563120238783174388,
      0.755404408355003033895, 0.617876244402643748447, 0.458016777657227386342,
      0.28160355077925891323,  0.0950125098376374401853};
  static constexpr std::array<double, 8> weights = {
      0.0271524594117540948518, 0.0622535239386478928628, 0.0951585116824927848099,
      0.124628971255533872052,  0.149595988816576732082,  0.169156519395002538189,
      0.182603415044923588867,  0.189450610455068496285};
};

// Integral of f over [a, b] with the N-point rule. f is called exactly N times.
template <int N, typename Scalar, typename F>
Scalar gauss_legendre(F&& f, Scalar a, Scalar b) noexcept {
  const Scalar half = (b - a) / Scalar(2);
  const Scalar mid = (a + b) / Scalar(2);
  Scalar sum = 0;
  for (std::size_t i = 0; i < GaussLegendre<N>::nodes.size(); ++i) {
    const Scalar dx = half * Scalar(GaussLegendre<N>::nodes[i]);
    sum += Scalar(GaussLegendre<N>::weights[i]) * (f(mid - dx) + f(mid + dx));
  }
  return sum * half;
}

}  // namespace steadyfeed
