#pragma once
// Setpoints taken at the controller's pace from a planner fed at the host's: a TickSink that
// queues ProgramPlanner's records, for host code with one loop and no thread of its own. The
// host pushes the next piece of the path (ProgramPlanner::plan_points(points, more),
// ProgramPlanner::on_run with Run::continues, or GcodeReader::feed) only while size() is below
// its mark: that is the back-pressure. The planner releases setpoints a window at a time
// (ProgramSettings::window_vertices), so the queue stays below the mark plus about two windows'
// setpoints however long the run. Planning time: on_tick() allocates as the queue grows; pop()
// and size() are noexcept.
//
//   steadyfeed::SetpointQueue queue;
//   steadyfeed::ProgramPlanner planner(settings, machine, queue);
//   for (;;) {  // once per servo tick
//     while (queue.size() < 5000 && more) planner.plan_points(next_piece(), more = !last_piece());
//     steadyfeed::TickRecord r;
//     if (!queue.pop(r)) break;  // everything stepped
//     send_to_drives(r.joints);
//   }

#include <cstddef>
#include <deque>

#include "steadyfeed/io/program.hpp"

namespace steadyfeed {

// The planner's records in time order, taken one per servo tick with pop().
class SetpointQueue final : public TickSink {
 public:
  // Queues the planner's records; `report`, when given, gets its run statistics and warnings
  // and must outlive the queue.
  explicit SetpointQueue(TickSink* report = nullptr) : report_(report) {}

  void on_tick(const TickRecord& record) override { ticks_.push_back(record); }
  void on_run(const RunStats& stats) override {
    if (report_) report_->on_run(stats);
  }
  void on_warning(const Warning& warning) override {
    if (report_) report_->on_warning(warning);
  }

  // Takes the oldest record into `out`; false when none is queued.
  bool pop(TickRecord& out) noexcept {
    if (ticks_.empty()) return false;
    out = ticks_.front();
    ticks_.pop_front();
    return true;
  }
  // Records queued [count].
  std::size_t size() const noexcept { return ticks_.size(); }

 private:
  std::deque<TickRecord> ticks_;
  TickSink* report_;
};

}  // namespace steadyfeed
