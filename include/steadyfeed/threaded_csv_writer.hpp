#pragma once
// The CSV setpoint stream formatted on two threads: the byte stream is exactly CsvWriter's,
// but rows are collected in blocks and each block is formatted partly by the caller's thread
// and partly by a worker thread, which also writes it. Shortest round-trip printing of ten
// doubles per row costs more than planning the row, so this is what lets planner_cli keep up
// with a fast planner on a two-core machine. Planning-time I/O, never per servo tick.
//
// Example:
//   steadyfeed::FileOutput out("setpoints.csv");
//   steadyfeed::ThreadedCsvWriter writer(out);  // writes the header line, starts the worker
//   ... writer.on_tick(record) for each tick ...
//   writer.finish();                            // writes the rest; throws OutputError
//   out.close();

#include <array>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "steadyfeed/program.hpp"
#include "steadyfeed/setpoint_writer.hpp"

namespace steadyfeed {

// A TickSink writing the same bytes as CsvWriter through two threads (see above). `out` is
// used only by the worker between construction and finish(), and must outlive the writer.
class ThreadedCsvWriter final : public TickSink {
 public:
  // Rows collected before a block is handed over [rows].
  static constexpr std::size_t block_rows = 4096;
  // Blocks that may wait for the worker, so that neither thread waits for the other when one
  // is briefly slower (the machine is shared) [blocks].
  static constexpr std::size_t depth = 4;
  // Share of each block the caller's thread formats itself [-]; the worker formats the rest
  // and writes, which balances the two when planning costs about half as much as formatting.
  static constexpr double caller_share = 0.4;

  // Writes the header line and starts the worker. Throws OutputError.
  explicit ThreadedCsvWriter(ByteSink& out);
  // Stops the worker; rows not yet written by finish() are dropped (after an error).
  ~ThreadedCsvWriter() override;
  ThreadedCsvWriter(const ThreadedCsvWriter&) = delete;
  ThreadedCsvWriter& operator=(const ThreadedCsvWriter&) = delete;

  // Collects one row. Throws OutputError if writing an earlier block failed.
  void on_tick(const TickRecord& record) override;
  // Writes every collected row and stops the worker. Throws OutputError. Further rows throw.
  void finish();

 private:
  // One row's columns in stream order (the run index as an integer).
  struct Row {
    std::array<double, 10> values;
    std::uint64_t run;
  };
  // A block of rows and the caller's formatted share of it.
  struct Block {
    std::vector<Row> rows;
    std::size_t split = 0;  // rows [0, split) are formatted in `text`
    std::string text;       // the caller's share
    bool queued = false;    // handed to the worker, under mutex_
  };
  // Formats rows [begin, end) of `rows` into `text` (replacing it).
  static void format(const std::vector<Row>& rows, std::size_t begin, std::size_t end,
                     std::string& text);
  // Formats the caller's share of the current block and queues it; waits for a free block.
  void submit();
  // Waits until the worker has written every queued block; rethrows its error.
  void drain();
  void work();

  ByteSink* out_;
  std::array<Block, depth> blocks_;
  std::size_t filling_ = 0;  // block being filled (caller's thread)
  std::string worker_text_;  // the worker's share of the block it writes
  bool finished_ = false;    // finish() ran (caller's thread only)

  std::mutex mutex_;
  std::condition_variable changed_;
  bool stop_ = false;         // the worker should exit once the queue is empty, under mutex_
  std::exception_ptr error_;  // what the worker's write threw, under mutex_
  std::thread worker_;        // started last, after every member above
};

}  // namespace steadyfeed
