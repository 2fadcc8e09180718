// Host code that feeds a controller as it goes: a 20000-vertex vase-mode helix is generated a
// piece at a time and pushed into the planner only while the setpoint queue is short; the
// controller takes one setpoint per servo tick. Prints every 100000th setpoint and the longest
// the queue got: the mark plus at most about two windows' setpoints, however long the helix.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "steadyfeed/io/config.hpp"
#include "steadyfeed/io/program.hpp"
#include "steadyfeed/io/setpoint_queue.hpp"

namespace {

// The next `count` vertices of the helix from vertex `first` (radius 30 mm, 200 a turn).
std::vector<steadyfeed::ListedPoint> helix_piece(std::size_t first, std::size_t count) {
  std::vector<steadyfeed::ListedPoint> points;
  for (std::size_t i = first; i < first + count; ++i) {
    const double a = 2 * M_PI * static_cast<double>(i) / 200;
    points.push_back({{30 * std::cos(a), 30 * std::sin(a), 0.2 + 0.02 * i / 200.0}, i + 1});
  }
  return points;
}

// Stands in for the controller's output stage.
void send_to_drives(const steadyfeed::TickRecord& r, long tick) {
  if (tick % 100000 == 0)
    std::printf("%8ld  t %8.3f s  carriages %9.4f %9.4f %9.4f mm\n", tick, r.t, r.joints.x(),
                r.joints.y(), r.joints.z());
}

}  // namespace

int main() {
  using namespace steadyfeed;
  Config config = default_config();
  config.planner.motion.speed = 40;  // mm/s
  config.planner.speed_overrides_feed = true;
  SetpointQueue queue;
  ProgramPlanner planner(program_settings(config, "helix"), make_machine(config.machine), queue);
  constexpr std::size_t vertices = 20000, piece = 256, mark = 5000;  // [count]
  std::size_t next = 0, longest = 0;
  long tick = 0;
  try {
    for (;;) {  // one pass per servo tick
      while (queue.size() < mark && next < vertices) {
        const std::size_t count = std::min(piece, vertices - next);
        planner.plan_points(helix_piece(next, count), next + count < vertices);
        next += count;
      }
      longest = std::max(longest, queue.size());
      TickRecord r;
      if (!queue.pop(r)) break;
      send_to_drives(r, tick++);
    }
  } catch (const Error& e) {
    std::printf("stopped: %s\n", e.what());
    return 1;
  }
  std::printf("%ld setpoints; the queue was never above %zu\n", tick, longest);
  return 0;
}
