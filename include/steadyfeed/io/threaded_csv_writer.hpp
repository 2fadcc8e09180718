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
#include <thread>
#include <vector>

#include "steadyfeed/io/program.hpp"
#include "steadyfeed/io/setpoint_writer.hpp"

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
  // Share of each block the caller's thread formats itself at first [-]; the worker formats
  // the rest and writes. The share then follows whichever thread waits, by share_step per
  // block within [min_share, max_share], since planning costs differ between machines and
  // programs (a delta prints three more numbers per row and plans more per tick).
  static constexpr double initial_share = 0.4;
  static constexpr double share_step = 0.02;
  static constexpr double min_share = 0.05;
  static constexpr double max_share = 0.95;

  // The caller's current share [-] (for tests and benchmarks).
  double caller_share() const noexcept { return share_; }

  // Writes the header line and starts the worker. Throws OutputError.
  explicit ThreadedCsvWriter(ByteSink& out);
  // Stops the worker; rows not yet written by finish() are dropped (after an error).
  ~ThreadedCsvWriter() override;
  ThreadedCsvWriter(const ThreadedCsvWriter&) = delete;
  ThreadedCsvWriter& operator=(const ThreadedCsvWriter&) = delete;

  // Collects one row. Throws OutputError if writing an earlier block failed (again on every
  // later call: the stream is broken).
  void on_tick(const TickRecord& record) override;
  // Writes every collected row and stops the worker. Throws OutputError, again on every later
  // call after a failure. Further rows throw.
  void finish();

 private:
  // One row's columns in stream order (the run index as an integer).
  struct Row {
    SetpointValues values;
    std::uint64_t run;
  };
  // A block of rows and the caller's formatted share of it.
  struct Block {
    std::vector<Row> rows;
    std::size_t split = 0;      // rows [0, split) are formatted in `text`
    std::vector<char> text;     // room for a whole block's text, sized once
    std::size_t text_size = 0;  // bytes of the caller's share in `text`
    bool queued = false;        // handed to the worker, under mutex_
  };
  // Formats rows [begin, end) of `rows` into `text`; returns the bytes written.
  static std::size_t format(CsvRowFormatter& formatter, const std::vector<Row>& rows,
                            std::size_t begin, std::size_t end, char* text) noexcept;
  // Formats the caller's share of the current block and queues it; waits for a free block.
  void submit();
  // Waits until the worker has written every queued block; rethrows its error.
  void drain();
  void work();

  ByteSink* out_;
  std::array<Block, depth> blocks_;
  std::size_t filling_ = 0;        // block being filled (caller's thread)
  std::vector<char> worker_text_;  // the worker's share of the block it writes
  CsvRowFormatter caller_format_;  // column memory of the caller's thread
  CsvRowFormatter worker_format_;  // column memory of the worker
  bool finished_ = false;          // finish() ran (caller's thread only)
  std::exception_ptr failed_;      // the error the caller was given, rethrown ever after
  double share_ = initial_share;   // caller's thread only
  std::uint64_t idle_seen_ = 0;    // worker_idle_ when the caller last looked

  std::mutex mutex_;
  std::condition_variable changed_;
  bool stop_ = false;              // the worker should exit once the queue is empty, under mutex_
  std::exception_ptr error_;       // what the worker's write threw, under mutex_
  std::uint64_t worker_idle_ = 0;  // times the worker found nothing queued, under mutex_
  std::thread worker_;             // started last, after every member above
};

}  // namespace steadyfeed
