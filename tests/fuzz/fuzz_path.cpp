// libFuzzer target for build_paths() and the Stepper in both modes.
//
// Input layout (missing bytes read as 0):
//   byte 0   bits 0-1 blend shape (parabola, rational, circular, g2), bit 2 tolerance sizing,
//            bit 3 angles and merge distance follow, bit 4 overrides follow, bits 5-7
//            coordinate scale
//   settings one selector byte each (see Bytes::setting): blend size, weight, speed,
//            acceleration, servo period [, merge distance, collinear and reversal angle]
//            [, override count, then per override: vertex, shape/sizing byte, size, weight]
//   points   three coordinates each, one tag byte per coordinate (see Bytes::coordinate)
//
// Findings (trap): an exception other than steadyfeed::Error; non-finite setpoint fields; speed
// below 0 or above the cruise speed by more than 1e-9 relative; a run that does not finish in
// setpoint_count() steps at the path end point exactly with zero speed and velocity; a run that
// does not start and end where the polyline does; a tolerance blend whose reported or measured
// deviation exceeds its tolerance by more than 1e-9 (relative for tolerances above 1 mm; the
// measured one also by 8 ulps of the vertex coordinates); gaps or non-finite lengths in a run.
// The reproducers in tests/fuzz/findings/ are rejected cleanly since the library fixes; they
// stay as seeds for regression runs.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fuzz_finding.hpp"
#include "steadyfeed/core/motion_profile.hpp"
#include "steadyfeed/core/path.hpp"
#include "steadyfeed/core/stepper.hpp"
#include "steadyfeed/plan/error.hpp"
#include "steadyfeed/plan/path_builder.hpp"

const char* const steadyfeed::fuzz::target_name = "fuzz_path";

namespace {

using steadyfeed::fuzz::finding;
using steadyfeed::fuzz::require;

using steadyfeed::BlendSettings;
using steadyfeed::BlendShape;
using steadyfeed::BlendSizing;
using steadyfeed::Path;
using steadyfeed::PathSet;
using steadyfeed::PathSettings;

// Most points decoded from one input [count].
constexpr std::size_t max_points = 256;
// Most setpoints stepped per input, over all runs and both modes [count].
constexpr std::int64_t tick_budget = 50000;
// Allowed relative excess of the speed over the cruise speed [-].
constexpr double speed_slack = 1e-9;
// Allowed excess of a blend's deviation over its tolerance [mm, relative above 1 mm].
constexpr double tolerance_slack = 1e-9;

// Reads the input front to back; past the end every byte is 0.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool empty() const { return at_ >= size_; }
  std::uint8_t byte() { return at_ < size_ ? data_[at_++] : 0; }
  double raw_double() {
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits |= static_cast<std::uint64_t>(byte()) << (8 * i);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }

  // A setting around `typical`: selectors 0-7 are edge cases (zero, negative, NaN, +-inf, the
  // smallest denormal, huge, a raw double); 8-255 give typical * 2^((b - 128) / 16).
  double setting(double typical) {
    const std::uint8_t b = byte();
    switch (b) {
      case 0:
        return 0.0;
      case 1:
        return -typical;
      case 2:
        return std::numeric_limits<double>::quiet_NaN();
      case 3:
        return std::numeric_limits<double>::infinity();
      case 4:
        return -std::numeric_limits<double>::infinity();
      case 5:
        return std::numeric_limits<double>::denorm_min();
      case 6:
        return 1e300;
      case 7:
        return raw_double();
      default:
        return typical * std::exp2((static_cast<int>(b) - 128) / 16.0);
    }
  }

  // One coordinate: tags 0-199 and 250-255 are (tag - 100) * scale; 200-239 repeat the previous
  // point's coordinate (duplicates, collinear and reversed edges); 240-249 are edge cases.
  double coordinate(double previous, double scale) {
    const std::uint8_t t = byte();
    if (t >= 200 && t < 240) return previous;
    switch (t) {
      case 240:
        return std::numeric_limits<double>::quiet_NaN();
      case 241:
        return std::numeric_limits<double>::infinity();
      case 242:
        return 1e300;
      case 243:
        return -1e300;
      case 244:
        return 1e-300;
      case 245:
        return raw_double();
      case 246:
        return std::nextafter(previous, std::numeric_limits<double>::infinity());
      case 247:
        return previous - 1e-12;
      case 248:
        return previous + 1e-6;
      case 249:
        return previous * 1e6;
      default:
        return (static_cast<int>(t) - 100) * scale;
    }
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

BlendSettings decode_blend(std::uint8_t kind, Bytes& in) {
  BlendSettings b;
  b.shape = static_cast<BlendShape>(kind & 3u);  // all four shapes, G2 included
  b.sizing = (kind & 4u) != 0 ? BlendSizing::tolerance : BlendSizing::delta;
  b.size = in.setting(b.sizing == BlendSizing::tolerance ? 0.05 : 1.0);
  b.weight = in.setting(2.0);
  return b;
}

bool finite(const steadyfeed::Setpoint& sp) {
  return std::isfinite(sp.t) && std::isfinite(sp.s) && std::isfinite(sp.speed) &&
         std::isfinite(sp.tangential_acceleration) && sp.position.allFinite() &&
         sp.velocity.allFinite() && sp.acceleration.allFinite() && std::isfinite(sp.u);
}

// Steps one run to the end and checks every setpoint.
void step_run(const Path& path, const steadyfeed::MotionSettings& motion,
              steadyfeed::StepperMode mode, std::int64_t& budget) {
  const steadyfeed::Stepper probe(path, motion, mode);
  if (steadyfeed::is_error(probe.status())) {
    // Rejected cleanly: then every tick must say so and write nothing.
    steadyfeed::Setpoint untouched;
    untouched.s = -1;
    require(probe.done(), "done() is false for a refused run");
    require(steadyfeed::Stepper(path, motion, mode).step(untouched) == probe.status() &&
                untouched.s == -1,
            "a refused run's step() wrote a setpoint or changed its status");
    return;
  }
  const std::int64_t count = probe.setpoint_count();
  const double length = path.length();
  if (count < 2)
    finding("setpoint_count() = " + std::to_string(count) + " < 2 for a run of length " +
            std::to_string(length));
  if (count > budget) {
    budget = 0;
    return;
  }
  budget -= count;
  steadyfeed::Stepper stepper(path, motion, mode);
  const double cruise = motion.speed;
  steadyfeed::Setpoint sp;
  for (std::int64_t k = 0; k < count; ++k) {
    require(!stepper.done(), "done() before the last setpoint");
    const steadyfeed::TickStatus status = stepper.step(sp);
    require(finite(sp), "a setpoint field is NaN or infinite");
    require(sp.speed >= 0, "negative path speed");
    require(sp.speed <= cruise * (1 + speed_slack), "path speed above the cruise speed");
    require(sp.segment < path.size(), "setpoint segment index out of range");
    require(sp.u >= 0 && sp.u <= 1, "setpoint parameter outside [0, 1]");
    require(sp.tick == k, "setpoint tick is not the call count");
    if (k + 1 < count) {
      require(status == steadyfeed::TickStatus::working, "finished before setpoint_count()");
    } else {
      require(status == steadyfeed::TickStatus::finished, "not finished at setpoint_count()");
      require(sp.position == path.end_point(), "last setpoint is not the path end point exactly");
      require(sp.speed == 0, "last setpoint speed is not zero");
      require(sp.velocity.isZero(0), "last setpoint velocity is not zero");
      require(stepper.done(), "done() is false after the last setpoint");
    }
  }
}

// The distinct points build_paths() keeps: consecutive points within merge_distance merged.
std::vector<Eigen::Vector3d> distinct(const std::vector<Eigen::Vector3d>& points, double merge) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& p : points)
    if (out.empty() || !((p - out.back()).norm() <= merge)) out.push_back(p);
  return out;
}

void check_paths(const PathSet& set, const std::vector<Eigen::Vector3d>& points,
                 const PathSettings& settings) {
  require(!set.runs.empty(), "build_paths returned no runs");
  const std::vector<Eigen::Vector3d> kept = distinct(points, settings.merge_distance);
  require(set.runs.front().start_point() == kept.front(), "first run does not start at point 0");
  require(set.runs.back().end_point() == kept.back(), "last run does not end at the last point");

  // Effective blend settings per vertex; vertices with several overrides are not checked.
  std::vector<const BlendSettings*> blend_of(points.size(), &settings.blend);
  std::vector<int> overrides(points.size(), 0);
  for (const steadyfeed::BlendOverride& o : settings.overrides) {
    blend_of[o.vertex] = &o.blend;
    ++overrides[o.vertex];
  }
  for (std::size_t r = 0; r < set.runs.size(); ++r) {
    const Path& path = set.runs[r];
    require(!path.empty(), "an empty run");
    require(std::isfinite(path.length()), "a run of finite points has a non-finite length");
    if (r > 0) require(path.start_point() == set.runs[r - 1].end_point(), "runs do not join");
    for (std::size_t i = 0; i + 1 < path.size(); ++i)
      require(path.segment(i).p2 == path.segment(i + 1).p0, "a gap between segments");
    for (const steadyfeed::Segment<double>& seg : path.segments()) {
      if (seg.corner < 0) continue;
      require(static_cast<std::size_t>(seg.corner) < path.corners().size(), "bad corner index");
      const steadyfeed::CornerReport& c = path.corners()[static_cast<std::size_t>(seg.corner)];
      require(c.kind == steadyfeed::CornerKind::blended, "a blend segment names a non-blend");
      require(c.vertex < points.size(), "corner vertex index out of range");
      require(c.delta <= c.delta_requested, "blend delta above the requested delta");
      const BlendSettings& b = *blend_of[c.vertex];
      if (overrides[c.vertex] > 1 || b.sizing != BlendSizing::tolerance) continue;
      const double allowed = b.size + tolerance_slack * std::max(1.0, b.size);
      require(c.deviation <= allowed, "reported blend deviation above the tolerance");
      // Measured in absolute coordinates, which carry rounding of a few ulps of their size.
      const Eigen::Vector3d& vertex = points[c.vertex];
      const double rounding =
          8 * std::numeric_limits<double>::epsilon() * vertex.lpNorm<Eigen::Infinity>();
      const double measured = (seg.point(0.5) - vertex).norm();
      require(measured <= allowed + rounding, "measured blend deviation above the tolerance");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  const std::uint8_t head = in.byte();
  static constexpr double scales[8] = {1.0, 0.1, 0.01, 10.0, 1e-4, 1e3, 1e-8, 1e6};
  const double scale = scales[head >> 5];

  PathSettings settings;
  settings.blend = decode_blend(head, in);
  steadyfeed::MotionSettings motion;
  motion.speed = in.setting(50.0);
  motion.acceleration = in.setting(500.0);
  motion.servo_period = in.setting(1e-2);
  if ((head & 8u) != 0) {
    settings.merge_distance = in.setting(1e-9);
    settings.collinear_angle_deg = in.setting(1e-7);
    settings.reversal_angle_deg = in.setting(175.0);
  }
  if ((head & 16u) != 0) {
    const int n = in.byte() % 4;
    for (int i = 0; i < n; ++i) {
      steadyfeed::BlendOverride o;
      o.vertex = in.byte();
      o.blend = decode_blend(in.byte(), in);
      settings.overrides.push_back(o);
    }
  }
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  while (!in.empty() && points.size() < max_points) {
    Eigen::Vector3d p;
    for (int c = 0; c < 3; ++c) p[c] = in.coordinate(previous[c], scale);
    points.push_back(p);
    previous = p;
  }

  PathSet set;
  try {
    set = steadyfeed::build_paths(points, settings);
  } catch (const steadyfeed::Error&) {
    return 0;  // rejected cleanly
  } catch (const std::exception& e) {
    finding(std::string("build_paths threw a non-Error exception: ") + e.what());
  } catch (...) {
    finding("build_paths threw a non-std exception");
  }
  check_paths(set, points, settings);

  std::int64_t budget = tick_budget;
  for (const Path& path : set.runs) {
    step_run(path, motion, steadyfeed::StepperMode::exact, budget);
    step_run(path, motion, steadyfeed::StepperMode::taylor, budget);
  }
  return 0;
}
