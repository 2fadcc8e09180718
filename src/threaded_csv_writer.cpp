#include "steadyfeed/io/threaded_csv_writer.hpp"

#include <algorithm>

namespace steadyfeed {

ThreadedCsvWriter::ThreadedCsvWriter(ByteSink& out) : out_(&out) {
  { CsvWriter header(out); }  // the header line, written the same way as CsvWriter's
  for (Block& block : blocks_) {
    block.rows.reserve(block_rows);
    block.text.resize(block_rows * max_csv_row);  // sized once: formatting never fills
  }
  worker_text_.resize(block_rows * max_csv_row);
  worker_ = std::thread([this] { work(); });
}

ThreadedCsvWriter::~ThreadedCsvWriter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    // Blocks still queued are dropped: finish() was not called, so the stream is abandoned.
    for (Block& block : blocks_) block.queued = false;
  }
  changed_.notify_all();
  if (worker_.joinable()) worker_.join();
}

std::size_t ThreadedCsvWriter::format(CsvRowFormatter& formatter, const std::vector<Row>& rows,
                                      std::size_t begin, std::size_t end, char* text) noexcept {
  char* p = text;
  for (std::size_t i = begin; i < end; ++i) p += formatter.format(rows[i].values, rows[i].run, p);
  return static_cast<std::size_t>(p - text);
}

void ThreadedCsvWriter::on_tick(const TickRecord& r) {
  if (failed_) std::rethrow_exception(failed_);
  if (finished_) throw OutputError("setpoint written after the CSV stream was finished");
  std::vector<Row>& rows = blocks_[filling_].rows;
  rows.push_back({setpoint_values(r), r.run});
  if (rows.size() >= block_rows) submit();
}

void ThreadedCsvWriter::submit() {
  Block& block = blocks_[filling_];
  block.split = static_cast<std::size_t>(static_cast<double>(block.rows.size()) * share_);
  block.text_size = format(caller_format_, block.rows, 0, block.split, block.text.data());
  filling_ = (filling_ + 1) % depth;
  std::unique_lock<std::mutex> lock(mutex_);
  block.queued = true;
  changed_.notify_all();
  // The slower side takes less: the caller waits when the ring is full, the worker when empty.
  if (blocks_[filling_].queued)
    share_ = std::min(max_share, share_ + share_step);
  else if (worker_idle_ != idle_seen_)
    share_ = std::max(min_share, share_ - share_step);
  idle_seen_ = worker_idle_;
  // The next block must be free: written by the worker.
  changed_.wait(lock, [this] { return !blocks_[filling_].queued || error_; });
  if (error_) std::rethrow_exception(failed_ = error_);
  blocks_[filling_].rows.clear();
}

void ThreadedCsvWriter::drain() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] {
    if (error_) return true;
    for (const Block& block : blocks_)
      if (block.queued) return false;
    return true;
  });
  if (error_) std::rethrow_exception(failed_ = error_);
}

void ThreadedCsvWriter::finish() {
  if (failed_) std::rethrow_exception(failed_);
  if (finished_) return;
  finished_ = true;
  if (!blocks_[filling_].rows.empty()) submit();
  drain();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  worker_.join();
}

void ThreadedCsvWriter::work() {
  std::size_t next = 0;  // blocks are written in the order they were filled
  bool started = false;  // waiting for the first block is not idling
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    if (started && !stop_ && !blocks_[next].queued) ++worker_idle_;
    changed_.wait(lock, [&] { return stop_ || blocks_[next].queued; });
    if (!blocks_[next].queued) return;  // stopped with nothing left to write
    Block& block = blocks_[next];
    lock.unlock();
    std::exception_ptr error;
    try {
      const std::size_t size =
          format(worker_format_, block.rows, block.split, block.rows.size(), worker_text_.data());
      out_->write(block.text.data(), block.text_size);
      out_->write(worker_text_.data(), size);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (error) {
      error_ = error;  // the caller rethrows it; nothing more is written
      changed_.notify_all();
      return;
    }
    block.queued = false;
    started = true;
    next = (next + 1) % depth;
    changed_.notify_all();
  }
}

}  // namespace steadyfeed
