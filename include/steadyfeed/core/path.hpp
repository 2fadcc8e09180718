#pragma once
// A smoothed path: one run of contiguous segments from rest to rest, with the arc-length
// bookkeeping that the per-tick stepper needs.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "steadyfeed/core/arc_length.hpp"
#include "steadyfeed/core/arc_length_inverse.hpp"
#include "steadyfeed/core/arc_length_inverse_fit.hpp"
#include "steadyfeed/core/arc_length_table.hpp"
#include "steadyfeed/core/huge_pages.hpp"
#include "steadyfeed/core/segment.hpp"

namespace steadyfeed {

// How a polyline vertex was treated by the path builder.
enum class CornerKind : std::uint8_t {
  blended,    // replaced by a corner blend
  collinear,  // turning angle below the collinear threshold: the lines just continue
  stop,       // near-reversal: the path is split here into two runs with an exact stop
};

// Diagnostics of one inner polyline vertex.
struct CornerReport {
  std::size_t vertex = 0;                 // index of the vertex in the caller's point list
  CornerKind kind = CornerKind::blended;  // what was done
  double turning_angle = 0;               // angle between incoming and outgoing edge [rad]
  double delta_requested = 0;             // blend size asked for (from delta or tolerance) [mm]
  double delta = 0;           // blend size used: min(requested, |edge_in|/2, |edge_out|/2) [mm]
  bool capped = false;        // true when an edge cap made delta smaller than requested
  double deviation = 0;       // distance from the vertex to the path [mm]
  double peak_curvature = 0;  // largest curvature on the blend [1/mm]
  double weight = 1;          // middle weight of the blend [-] (1 for parabolas)
};

// Segments of one run, stored contiguously; built by build_paths() or by appending segments.
template <typename Scalar = double>
class BasicPath {
 public:
  using Vector = Eigen::Matrix<Scalar, 3, 1>;
  // Capacity of a rational blend's arc-length table (panels).
  static constexpr int table_panels = 64;
  // Most Newton steps parameter_at() takes; each stays inside a bracket of the root [-]. From a
  // good guess it takes one or two; 12 were too few after a poor one: a 10 ms tick that crossed
  // half of a sharp 0.054 mm blend (testgeometry.gcode) bisected its way to 3e-9 mm of the root
  // and stopped there, a ripple of 1.9e-7. 40 reach rounding there; a tick's worst case is 40
  // arc-length evaluations, about 1.5 us.
  static constexpr int max_newton_steps = 40;
  // Segments a cursor scans linearly before it switches to binary search.
  static constexpr std::size_t linear_scan = 8;
  // Fitted pieces of u(s) over the first half of a G2 blend, of equal length, the second half
  // mirroring it, u(s) = 1 - u(length - s). First g2_general_pieces general fits of 8 to 16
  // terms (0.6 KB a blend; up to about 100 degrees); where they miss, g2_min_pieces or twice as
  // many 8-term paired fits (u and du/ds in one two-lane pass, 4.6 or 9.2 KB a blend), which
  // must also meet the rate tolerance. u(s) has a branch point about a quarter of delta before
  // the blend's start whatever the angle, which sets the minimum, and one beside its middle
  // that closes in as (pi - theta)^2, which sets the most: 32 paired pieces reach about 110
  // degrees, 64 about 130 (docs/math.md). Sharper blends keep the Newton solve.
  static constexpr int g2_general_pieces = 4;
  static constexpr int g2_min_pieces = 32;
  static constexpr int g2_max_pieces = 64;

  // A position on the path.
  struct Location {
    std::size_t segment = 0;  // segment index
    Scalar u = 0;             // parameter within the segment [-]
  };

  // An empty path.
  BasicPath() = default;

  // Appends a segment; its length and start are (re)computed here. Planning time.
  void append(Segment<Scalar> segment) {
    segment.start = length_;
    segment.table = -1;
    segment.inverse = -1;
    segment.g2_pieces = 0;
    switch (segment.kind) {
      case SegmentKind::line:
        segment.length = (segment.p2 - segment.p0).norm();
        if (!(segment.direction.squaredNorm() > Scalar(0)) && segment.length > Scalar(0))
          segment.direction = (segment.p2 - segment.p0) / segment.length;
        break;
      case SegmentKind::parabola:
        parabolas_.emplace_back(segment.local_parabola());
        segment.table = static_cast<std::int32_t>(parabolas_.size() - 1);
        segment.length = parabolas_.back()(Scalar(1));
        break;
      case SegmentKind::rational: {
        const auto curve = segment.local_rational();
        tables_.emplace_back(curve);
        segment.table = static_cast<std::int32_t>(tables_.size() - 1);
        segment.length = tables_.back().total();
        break;
      }
      case SegmentKind::g2: {
        tables_.emplace_back(segment.local_g2());
        segment.table = static_cast<std::int32_t>(tables_.size() - 1);
        segment.length = tables_.back().total();
        break;
      }
    }
    length_ += segment.length;
    segments_.push_back(segment);
    if (segment.kind == SegmentKind::parabola) fit_inverse(segments_.size() - 1);
    if (segment.kind == SegmentKind::g2) fit_g2_inverse(segments_.size() - 1);
  }

  // Makes room for `segments` segments, of which `parabolas` parabolic and `rationals` rational
  // or G2 blends (`g2` of them G2), and `corners` corner records, so that building allocates
  // once. Planning time.
  void reserve(std::size_t segments, std::size_t parabolas, std::size_t rationals,
               std::size_t corners, std::size_t g2 = 0) {
    segments_.reserve(segments);
    parabolas_.reserve(parabolas);
    inverses_.reserve(parabolas + g2 * static_cast<std::size_t>(g2_min_pieces));
    tables_.reserve(rationals);
    corners_.reserve(corners);
  }

  // Adds a corner record and returns its index (for Segment::corner).
  std::int32_t add_corner(const CornerReport& report) {
    corners_.push_back(report);
    return static_cast<std::int32_t>(corners_.size() - 1);
  }

  // Number of segments.
  std::size_t size() const noexcept { return segments_.size(); }
  // True when there are no segments.
  bool empty() const noexcept { return segments_.empty(); }
  // Segment i.
  const Segment<Scalar>& segment(std::size_t i) const noexcept { return segments_[i]; }
  // All segments in order.
  const PathArray<Segment<Scalar>>& segments() const noexcept { return segments_; }
  // Corner diagnostics of the vertices inside this run (and the stop that ends it, if any).
  const PathArray<CornerReport>& corners() const noexcept { return corners_; }
  // Total arc length [mm].
  Scalar length() const noexcept { return length_; }
  // First point [mm].
  Vector start_point() const noexcept { return segments_.front().p0; }
  // Last point [mm].
  Vector end_point() const noexcept { return segments_.back().p2; }

  // Arc length from the start of segment i to parameter u [mm].
  Scalar arc_length(std::size_t i, Scalar u) const noexcept {
    const Segment<Scalar>& seg = segments_[i];
    switch (seg.kind) {
      case SegmentKind::line:
        return u * seg.length;
      case SegmentKind::parabola:
        return parabolas_[static_cast<std::size_t>(seg.table)](u);
      default:
        return table_arc_length(seg, u);
    }
  }

  // Arc length from u0 to u1 on segment i [mm], 0 <= u0 <= u1 <= 1, into `out` where one short
  // quadrature gives it exactly (a parabolic blend, QuadraticArcLength::short_step()); false
  // otherwise, `out` untouched: then arc_length(i, u1) - arc_length(i, u0) is the way.
  bool short_arc_length(std::size_t i, Scalar u0, Scalar u1, Scalar& out) const noexcept {
    const Segment<Scalar>& seg = segments_[i];
    if (seg.kind != SegmentKind::parabola) return false;
    return parabolas_[static_cast<std::size_t>(seg.table)].short_step(u0, u1, out);
  }

  // Arc lengths from the start of segment i at u = j / n, j = 0..n, into out[0..n] [mm]: the
  // values of arc_length(i, j / n) to rounding, in one sweep (planning: the feasibility grid).
  void grid_arc_lengths(std::size_t i, int n, Scalar* out) const noexcept {
    const Segment<Scalar>& seg = segments_[i];
    if (seg.kind == SegmentKind::parabola) {
      parabolas_[static_cast<std::size_t>(seg.table)].at_grid(n, out);
      return;
    }
    for (int j = 0; j <= n; ++j)
      out[j] = arc_length(i, static_cast<Scalar>(j) / static_cast<Scalar>(n));
  }

  // Parametric speed |d point / du| of segment i at u [mm].
  Scalar speed(std::size_t i, Scalar u) const noexcept {
    const Segment<Scalar>& seg = segments_[i];
    switch (seg.kind) {
      case SegmentKind::line:
        return seg.length;
      case SegmentKind::parabola:
        return parabolas_[static_cast<std::size_t>(seg.table)].speed(u);
      case SegmentKind::g2:
        return seg.local_g2().speed(u);
      case SegmentKind::rational:
      default:
        return seg.jet(u).first.norm();
    }
  }

  // Parameter u in segment i whose arc length from the segment start is `s_local` [mm], for any
  // `guess` in [0, 1]. Flat parabolic blends and G2 blends up to about 130 degrees answer from
  // their fitted inverse (see ArcLengthInverse, has_inverse(), fitted()); every other blend by
  // a safeguarded Newton iteration from
  // `guess`: at most max_newton_steps steps, each kept inside a bracket of the root that is
  // bisected when the step would leave it. Each step adds the second-order (Chebyshev)
  // correction -f'' dN^2 / (2 f'), f = s(u), f' = |b'|, f'' = b'.b''/|b'|, which leaves an error
  // of (f''^2 / (2 f'^2) - f''' / (6 f')) dN^3 to leading order, with
  // f''' / f' = (|b''|^2 + b'.b''') / |b'|^2 - (f''/f')^2. Once twice that bound is below rounding
  // the step is taken without a further arc-length evaluation (b''' = 0 on a parabola; a
  // rational blend's comes from its quadratic denominator); a bisection step is always checked.
  // (With f''' left out, a step from near the middle of a sharp blend, where f'' = 0, was once
  // taken unchecked 0.02 mm off.) Exact for lines.
  Scalar parameter_at(std::size_t i, Scalar s_local, Scalar guess) const noexcept {
    const Segment<Scalar>& seg = segments_[i];
    if (!(seg.length > Scalar(0))) return Scalar(0);
    if (s_local <= Scalar(0)) return Scalar(0);
    if (s_local >= seg.length) return Scalar(1);
    if (seg.kind == SegmentKind::line) return s_local / seg.length;
    if (seg.inverse >= 0) return fitted(i, s_local).u;
    const Scalar tolerance =
        Scalar(4) * std::numeric_limits<Scalar>::epsilon() * std::max(seg.length, Scalar(1));
    Scalar lo = 0, hi = 1;
    Scalar u = std::clamp(guess, Scalar(0), Scalar(1));
    for (int step = 0; step < max_newton_steps; ++step) {
      const Scalar f = arc_length(i, u) - s_local;
      if (f > Scalar(0))
        hi = u;
      else
        lo = u;
      if (std::fabs(f) <= tolerance) break;
      const auto jet = seg.jet(u);
      const Scalar d1 = jet.first.norm();
      if (!(d1 > Scalar(0))) {
        u = (lo + hi) / Scalar(2);
        continue;
      }
      const Scalar ratio = jet.first.dot(jet.second) / (d1 * d1);  // f'' / f'
      const Scalar newton = -f / d1;
      const Scalar next = u + newton - ratio * newton * newton / Scalar(2);
      if (!(next > lo && next < hi)) {
        u = (lo + hi) / Scalar(2);
        continue;
      }
      // f''' / f' = (|b''|^2 + b'.b''') / |b'|^2 - (f''/f')^2.
      const Scalar third =
          (jet.second.squaredNorm() + jet.first.dot(seg.third_derivative(u, jet))) / (d1 * d1) -
          ratio * ratio;
      const Scalar left = (ratio * ratio + std::fabs(third) / Scalar(3)) *
                          std::fabs(newton * newton * newton) * d1;  // twice the bound [mm]
      u = next;
      if (left <= tolerance) break;
    }
    return u;
  }

  // True when segment i answers parameter_at() from a fitted polynomial, without arc-length
  // evaluations and whatever the guess.
  bool has_inverse(std::size_t i) const noexcept { return segments_[i].inverse >= 0; }
  // u [-] and du/ds [1/mm] at arc length s_local in [0, length] from the start of segment i,
  // which has_inverse(i), from its fitted polynomial (a G2 blend's piece, mirrored past its
  // middle); du_ds is 0 where the fit's rate is not accurate enough (has_rate() false).
  typename ArcLengthInverse<Scalar>::Rate fitted(std::size_t i, Scalar s_local) const noexcept {
    const Segment<Scalar>& seg = segments_[i];
    const auto first = static_cast<std::size_t>(seg.inverse);
    if (seg.kind != SegmentKind::g2) return rate_of(inverses_[first], s_local);
    return g2_fitted(seg, s_local);
  }

  // Asks the cache for the fitted pieces of segment i if it is a G2 blend (a hint, no effect on
  // results): called as a tick enters the segment before, it hides the memory latency of a
  // path of short G2 blends, whose pieces do not all stay in cache.
  void prefetch_g2(std::size_t i) const noexcept {
    if (i >= segments_.size() || segments_[i].g2_pieces == 0 || segments_[i].inverse < 0) return;
    const auto first = static_cast<std::size_t>(segments_[i].inverse);
    const auto* begin = reinterpret_cast<const char*>(&inverses_[first]);
    const std::size_t bytes = sizeof(ArcLengthInverse<Scalar>) * segments_[i].g2_pieces;
    for (std::size_t b = 0; b < bytes; b += 64) __builtin_prefetch(begin + b);  // 64-byte lines
  }

  // The fitted u(s) of segment i (a G2 blend's first piece), or an empty fit (valid() false)
  // where !has_inverse(i).
  const ArcLengthInverse<Scalar>& inverse(std::size_t i) const noexcept {
    static constexpr ArcLengthInverse<Scalar> none{};  // constant-initialised: no guard
    const std::int32_t k = segments_[i].inverse;
    return k >= 0 ? inverses_[static_cast<std::size_t>(k)] : none;
  }

  // Index of the segment containing arc length s [mm], searching forward from `from`: a few
  // segments linearly, then binary search, so at most linear_scan + 64 comparisons.
  std::size_t find_segment(Scalar s, std::size_t from) const noexcept {
    const std::size_t n = segments_.size();
    std::size_t i = std::min(from, n - 1);
    for (std::size_t k = 0; k < linear_scan; ++k) {
      if (i + 1 >= n || s < segments_[i].start + segments_[i].length) return i;
      ++i;
    }
    std::size_t lo = i, hi = n - 1;  // answer in [lo, hi]
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo + 1) / 2;
      if (segments_[mid].start <= s)
        lo = mid;
      else
        hi = mid - 1;
    }
    return lo;
  }

  // Segment and parameter at path arc length s [mm] (clamped to the path).
  Location locate(Scalar s) const noexcept {
    if (segments_.empty()) return {};
    s = std::clamp(s, Scalar(0), length_);
    const std::size_t i = find_segment(s, 0);
    const Segment<Scalar>& seg = segments_[i];
    const Scalar local = s - seg.start;
    const Scalar guess = seg.length > Scalar(0) ? local / seg.length : Scalar(0);
    return {i, parameter_at(i, local, guess)};
  }

  // The same path in another scalar type (for example float for a small controller). Lengths
  // and tables are recomputed in the new type.
  template <typename Other>
  BasicPath<Other> cast() const {
    BasicPath<Other> out;
    for (const CornerReport& c : corners_) out.add_corner(c);
    for (const Segment<Scalar>& s : segments_) {
      Segment<Other> t;
      t.kind = s.kind;
      t.p0 = s.p0.template cast<Other>();
      t.p1 = s.p1.template cast<Other>();
      t.p2 = s.p2.template cast<Other>();
      t.local = QuadraticBezier<3, Other>(s.local.control_points().template cast<Other>());
      t.direction = s.direction.template cast<Other>();
      t.weight = static_cast<Other>(s.weight);
      t.corner = s.corner;
      out.append(t);
    }
    return out;
  }

 private:
  // arc_length() of a blend with a table (G2, rational), kept out of line: inlined, it made
  // arc_length() too large to inline into the Taylor tick, which then took up to 1.28x as long
  // on parabola paths (BM_tick/taylor/four, against 57a647b).
  __attribute__((noinline)) Scalar table_arc_length(const Segment<Scalar>& seg,
                                                    Scalar u) const noexcept {
    const auto& table = tables_[static_cast<std::size_t>(seg.table)];
    return seg.kind == SegmentKind::g2 ? table.at(seg.local_g2(), u)
                                       : table.at(seg.local_rational(), u);
  }

  // Fits u(s) of parabola segment i when it is flat enough (planning time). Only the fits that
  // exist are kept: most blends of a printing path turn too sharply for one, and a slot each
  // would be 144 bytes per blend written for nothing.
  void fit_inverse(std::size_t i) {
    Segment<Scalar>& seg = segments_[i];
    // The stepper evaluates a fitted blend as v^2 e0 + u^2 e2 about its vertex, which holds for
    // every blend built as documented (Segment::blend); any other keeps the general jet.
    if (!(seg.local.control_point(1).array() == Scalar(0)).all()) return;
    const auto& arc = parabolas_[static_cast<std::size_t>(seg.table)];
    const auto inverse = ArcLengthInverseFitter<Scalar>::fit(seg.local_parabola(), seg.length,
                                                             [&](Scalar u) { return arc(u); });
    if (!inverse.valid()) return;
    inverses_.push_back(inverse);
    seg.inverse = static_cast<std::int32_t>(inverses_.size() - 1);
  }

  // fitted() on a G2 blend: its piece, mirrored past the middle. Pieces of equal length:
  // t = s scale() / 2 counts piece lengths, its whole part is the piece and 2 frac(t) - 1 the
  // piece's own variable, with no division and no second rounding of s.
  typename ArcLengthInverse<Scalar>::Rate g2_fitted(const Segment<Scalar>& seg,
                                                    Scalar s_local) const noexcept {
    const auto first = static_cast<std::size_t>(seg.inverse);
    const bool mirrored = s_local > seg.length * Scalar(0.5);
    const Scalar s = mirrored ? seg.length - s_local : s_local;
    const Scalar t = s * (inverses_[first].scale() * Scalar(0.5));
    const int p = std::min(static_cast<int>(t), static_cast<int>(seg.g2_pieces) - 1);
    const ArcLengthInverse<Scalar>& fit = inverses_[first + static_cast<std::size_t>(p)];
    const Scalar frac = t - static_cast<Scalar>(p);
    auto r = fit.paired() ? fit.paired_rate(Scalar(2) * frac - Scalar(1))
                          : rate_of(fit, frac * (seg.length / Scalar(2 * g2_general_pieces)));
    if (mirrored) r.u = Scalar(1) - r.u;
    return r;
  }

  static typename ArcLengthInverse<Scalar>::Rate rate_of(const ArcLengthInverse<Scalar>& fit,
                                                         Scalar s) noexcept {
    if (fit.has_rate()) return fit.with_rate(s);
    return {fit(s), Scalar(0)};
  }

  // Fits u(s) of G2 segment i in Segment::g2_pieces pieces over its first half when its legs are
  // equal (every blend the builder makes), so that its speed is even about u = 1/2: the general
  // pieces, or else the fewest paired pieces, from g2_min_pieces doubling up to g2_max_pieces,
  // that all meet the tolerance; the nodes come from the Newton solve on the segment's
  // arc-length table, which also checks them. Planning time.
  void fit_g2_inverse(std::size_t i) {
    const Segment<Scalar>& seg = segments_[i];
    const G2Blend<3, Scalar> curve = seg.local_g2();
    if (!equal_leg_lengths(static_cast<double>(curve.e0().squaredNorm()),
                           static_cast<double>(curve.e2().squaredNorm())))
      return;
    const std::size_t first = inverses_.size();
    if (fit_g2_general(i, curve)) {
      segments_[i].inverse = static_cast<std::int32_t>(first);
      segments_[i].g2_pieces = static_cast<std::uint8_t>(g2_general_pieces);
      return;
    }
    inverses_.resize(first);  // drop the general pieces that were fitted
    for (int pieces = g2_min_pieces; pieces <= g2_max_pieces; pieces *= 2) {
      if (fit_g2_pieces(i, curve, pieces)) {
        segments_[i].inverse = static_cast<std::int32_t>(first);
        segments_[i].g2_pieces = static_cast<std::uint8_t>(pieces);
        return;
      }
      inverses_.resize(first);  // drop the pieces of the failed attempt
    }
  }

  // Appends g2_general_pieces general fits (8 to 16 terms) of G2 segment i's first half to
  // inverses_; false at the first that misses the tolerance (the caller then drops them). A
  // piece whose rate misses its tolerance is kept: its ticks take 1 / |b'| (du_ds = 0).
  bool fit_g2_general(std::size_t i, const G2Blend<3, Scalar>& curve) {
    const Segment<Scalar>& seg = segments_[i];
    const auto& table = tables_[static_cast<std::size_t>(seg.table)];
    const Scalar piece = seg.length / Scalar(2 * g2_general_pieces);
    for (int k = 0; k < g2_general_pieces; ++k) {
      const Scalar s0 = Scalar(k) * piece;
      const auto fit = ArcLengthInverseFitter<Scalar>::fit_piece(
          piece, [&](Scalar s) { return parameter_at(i, s0 + s, (s0 + s) / seg.length); },
          [&](Scalar u) { return table.at(curve, u) - s0; },
          [&](Scalar u) { return curve.speed(u); });
      if (!fit.valid()) return false;
      inverses_.push_back(fit);
    }
    return true;
  }

  // Appends `pieces` paired fits of G2 segment i's first half to inverses_; false at the first
  // that misses the tolerance (the caller then drops them). The two pieces most likely to miss
  // are fitted first, the one where the blend meets its line and the one at its middle (each
  // next to a branch point of u(s)), so that too few pieces cost two fits, not all of them.
  bool fit_g2_pieces(std::size_t i, const G2Blend<3, Scalar>& curve, int pieces) {
    const Segment<Scalar>& seg = segments_[i];
    const auto& table = tables_[static_cast<std::size_t>(seg.table)];
    const Scalar piece = seg.length / Scalar(2 * pieces);
    const std::size_t first = inverses_.size();
    inverses_.resize(first + static_cast<std::size_t>(pieces));
    for (int j = 0; j < pieces; ++j) {
      const int k = j == 0 ? 0 : j == 1 ? pieces - 1 : j - 1;  // 0, last, 1, 2, ..
      const Scalar s0 = Scalar(k) * piece;
      // Newton from u = s / length (the speed varies by less than 1.4 over the blend), then one
      // more step: parameter_at() stops at 4 eps max(length, 1 mm), and on a piece this short
      // that noise in the nodes would show in the rate.
      const auto node = [&](Scalar s) {
        const Scalar u = parameter_at(i, s0 + s, (s0 + s) / seg.length);
        return u - (table.at(curve, u) - (s0 + s)) / curve.speed(u);
      };
      const auto fit = ArcLengthInverseFitter<Scalar>::fit_piece_paired(
          piece, node, [&](Scalar u) { return table.at(curve, u) - s0; },
          [&](Scalar u) { return curve.speed(u); });
      // A piece without an accurate rate would send its ticks to the square root and division
      // of the general jet; in float no fit has one, and the fit serves u alone.
      constexpr bool rate_possible = std::numeric_limits<Scalar>::digits >= 53;
      if (!fit.valid() || (rate_possible && !fit.has_rate())) return false;
      inverses_[first + static_cast<std::size_t>(k)] = fit;
    }
    return true;
  }

  // On huge pages once large (HugePageAllocator): long runs are built with far fewer faults.
  PathArray<Segment<Scalar>> segments_;
  PathArray<ArcLengthTable<Scalar, table_panels>> tables_;  // rational and G2 blends
  PathArray<QuadraticArcLength<3, Scalar>> parabolas_;      // parabolic blends
  PathArray<ArcLengthInverse<Scalar>> inverses_;            // the u(s) that were fitted
  PathArray<CornerReport> corners_;
  Scalar length_ = 0;
};

// The path type used throughout: double precision.
using Path = BasicPath<double>;

}  // namespace steadyfeed
