// libFuzzer target for the whole planner: G-code text through GcodeReader into ProgramPlanner,
// as planner_cli runs it, with small lookahead windows so that window hand-overs are exercised.
//
// Input: byte 0 chooses the settings (bit 0 the kinematics, delta or Cartesian; bits 1-2 the
// window, 16, 40, 0 (whole runs) or 1024 vertices; bits 3-4 the servo period, 1, 4, 20 or 50 ms;
// bit 5 the blend shape, parabola or g2); the remaining bytes are the G-code text, fed to the
// reader in one piece.
//
// Findings (trap): an exception other than steadyfeed::Error; a record with a non-finite field;
// time not advancing by one servo period per record; a negative speed; a run whose ticks break
// a machine limit (RunStats::limit_exceeded_ticks > 0: a plan the machine cannot follow is a
// bug); totals that disagree with the records and runs seen. A program is stopped after
// max_ticks records, which keeps one input fast without changing what is checked.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <sstream>
#include <string>

#include "fuzz_finding.hpp"
#include "steadyfeed/io/config.hpp"
#include "steadyfeed/io/gcode.hpp"
#include "steadyfeed/io/program.hpp"
#include "steadyfeed/plan/error.hpp"

const char* const steadyfeed::fuzz::target_name = "fuzz_program";

namespace {

using steadyfeed::fuzz::finding;
using steadyfeed::fuzz::require;

// Records of one input before it is stopped [count].
constexpr std::uint64_t max_ticks = 20000;

// Thrown by the sink to stop a long program; not a steadyfeed::Error, so it cannot be confused
// with the planner's own errors.
struct EnoughTicks {};

class CheckingSink final : public steadyfeed::TickSink {
 public:
  explicit CheckingSink(double period) : period_(period) {}

  void on_tick(const steadyfeed::TickRecord& r) override {
    require(std::isfinite(r.t) && std::isfinite(r.s) && r.position.allFinite() &&
                std::isfinite(r.speed) && std::isfinite(r.requested_speed) &&
                r.joints.allFinite() && std::isfinite(r.e) && std::isfinite(r.e_rate) &&
                r.joint_velocity.allFinite() && r.joint_acceleration.allFinite(),
            "a record has a non-finite field");
    require(r.speed >= 0, "a record has a negative speed");
    if (ticks_ > 0)
      require(std::fabs(r.t - last_t_ - period_) <= 1e-9 * std::max(1.0, r.t),
              "time does not advance by one servo period per record");
    last_t_ = r.t;
    if (++ticks_ >= max_ticks) throw EnoughTicks{};
  }

  void on_run(const steadyfeed::RunStats& stats) override {
    ++runs_;
    if (stats.limit_exceeded_ticks > 0)
      finding("run " + std::to_string(stats.index) + " (lines " + std::to_string(stats.first_line) +
              "-" + std::to_string(stats.last_line) + ") has " +
              std::to_string(stats.limit_exceeded_ticks) + " ticks above a machine limit");
  }

  std::uint64_t ticks() const { return ticks_; }
  std::uint64_t runs() const { return runs_; }

 private:
  double period_;
  double last_t_ = 0;
  std::uint64_t ticks_ = 0, runs_ = 0;
};

steadyfeed::Config settings_from(std::uint8_t control) {
  static constexpr std::size_t windows[4] = {16, 40, 0, 1024};
  static constexpr double periods[4] = {1e-3, 4e-3, 0.02, 0.05};
  steadyfeed::Config config = steadyfeed::default_config();
  config.machine.kinematics =
      (control & 1u) ? steadyfeed::Kinematics::cartesian : steadyfeed::Kinematics::delta;
  config.planner.window_vertices = windows[(control >> 1) & 3u];
  config.planner.motion.servo_period = periods[(control >> 3) & 3u];
  if (control & 32u) config.planner.path.blend.shape = steadyfeed::BlendShape::g2;
  return config;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const steadyfeed::Config config = settings_from(data[0]);
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  CheckingSink sink(config.planner.motion.servo_period);
  try {
    steadyfeed::ProgramPlanner planner(steadyfeed::program_settings(config, "fuzz.gcode"),
                                       steadyfeed::make_machine(config.machine), sink);
    steadyfeed::GcodeReader reader(steadyfeed::parse_options(config));
    std::istringstream in(text);
    reader.read(in, "fuzz.gcode", planner);
    const steadyfeed::ProgramTotals totals = planner.totals();
    require(totals.ticks == sink.ticks(), "totals.ticks differs from the records streamed");
    require(totals.runs == sink.runs(), "totals.runs differs from the runs reported");
    require(totals.limit_exceeded_ticks == 0, "totals count ticks above a machine limit");
  } catch (const EnoughTicks&) {
    return 0;
  } catch (const steadyfeed::Error&) {
    return 0;
  } catch (const std::exception& e) {
    finding(std::string("the planner threw a non-Error exception: ") + e.what());
  } catch (...) {
    finding("the planner threw a non-std exception");
  }
  return 0;
}
