// The setpoint stream writers: every printed number reads back to the same double, and the
// two-thread CSV writer produces exactly the single-thread writer's bytes and reports a failing
// output instead of losing rows.

#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "steadyfeed/io/setpoint_writer.hpp"
#include "steadyfeed/io/threaded_csv_writer.hpp"

namespace {

using steadyfeed::TickRecord;

// Bit pattern of a double, so that -0 and 0 differ.
std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// Records with values of every magnitude, signed zeros, subnormals, and joints that are either
// the position's own doubles (a Cartesian machine) or unrelated ones (a delta).
std::vector<TickRecord> sample_records(std::size_t count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-30, 30);
  auto value = [&]() -> double {
    switch (rng() % 16) {
      case 0:
        return 0.0;
      case 1:
        return -0.0;
      case 2:
        return std::numeric_limits<double>::denorm_min();
      case 3:
        return -std::numeric_limits<double>::max();
      default:
        return std::ldexp(mantissa(rng), exponent(rng));
    }
  };
  std::vector<TickRecord> records(count);
  for (std::size_t i = 0; i < count; ++i) {
    TickRecord& r = records[i];
    r.t = 1e-3 * static_cast<double>(i);
    r.s = value();
    r.position = {value(), value(), value()};
    r.speed = value();
    const bool cartesian = rng() % 2 == 0;
    for (int k = 0; k < 3; ++k) {
      // A Cartesian joint is the position's double; a -0/0 pair must still print apart.
      if (cartesian)
        r.joints[k] = r.position[k];
      else if (rng() % 4 == 0)
        r.joints[k] = r.position[k] == 0 ? -r.position[k] : value();
      else
        r.joints[k] = value();
    }
    r.e = value();
    r.e_rate = value();
    r.run = rng() % 3 == 0 ? std::numeric_limits<std::uint64_t>::max() : i / 100;
  }
  return records;
}

// The bytes CsvWriter writes for `records`.
std::string single_thread_csv(const std::vector<TickRecord>& records) {
  steadyfeed::MemoryOutput out;
  steadyfeed::CsvWriter writer(out);
  for (const TickRecord& r : records) writer.on_tick(r);
  return out.text();
}

TEST(CsvRow, EveryFieldReadsBackToTheSameDouble) {
  const std::vector<TickRecord> records = sample_records(20000, 1);
  char row[steadyfeed::max_csv_row];
  for (const TickRecord& r : records) {
    const std::size_t size = steadyfeed::format_csv_row(r, row);
    ASSERT_LE(size, steadyfeed::max_csv_row);
    ASSERT_EQ(row[size - 1], '\n');
    // Read back with the C library's parser, independent of std::to_chars.
    const std::string line(row, size - 1);
    std::vector<std::string> fields;
    std::stringstream stream(line);
    for (std::string f; std::getline(stream, f, ',');) fields.push_back(f);
    ASSERT_EQ(fields.size(), 12u) << line;
    const double expected[11] = {
        r.t,     r.s,          r.position.x(), r.position.y(), r.position.z(),
        r.speed, r.joints.x(), r.joints.y(),   r.joints.z(),   r.e,
        r.e_rate};
    for (int k = 0; k < 11; ++k)
      ASSERT_EQ(bits(std::strtod(fields[k].c_str(), nullptr)), bits(expected[k]))
          << "column " << steadyfeed::setpoint_columns[k] << " of " << line;
    ASSERT_EQ(std::strtoull(fields[11].c_str(), nullptr, 10), r.run) << line;
  }
}

// A stream whose columns often repeat the row above, as z within a layer or the cruise speed
// do, including a 0 followed by -0 and back, which print differently.
std::vector<TickRecord> repeating_records(std::size_t count, unsigned seed) {
  std::vector<TickRecord> records = sample_records(count, seed);
  std::mt19937_64 rng(seed + 1);
  for (std::size_t i = 1; i < count; ++i) {
    TickRecord& r = records[i];
    const TickRecord& above = records[i - 1];
    double* now[11] = {&r.t,     &r.s,          &r.position.x(), &r.position.y(), &r.position.z(),
                       &r.speed, &r.joints.x(), &r.joints.y(),   &r.joints.z(),   &r.e,
                       &r.e_rate};
    const double was[11] = {
        above.t,     above.s,          above.position.x(), above.position.y(), above.position.z(),
        above.speed, above.joints.x(), above.joints.y(),   above.joints.z(),   above.e,
        above.e_rate};
    for (int k = 0; k < 11; ++k) {
      const auto dice = rng() % 8;
      if (dice < 4)
        *now[k] = was[k];  // the same double again
      else if (dice == 4)
        *now[k] = -was[k];  // its negative: -0 after 0, 0 after -0
    }
    // A Cartesian machine's joints are its position; short texts ("0", "1") put the joints'
    // copies of x, y, z within a few bytes of them.
    if (rng() % 3 == 0) {
      if (rng() % 2 == 0) r.position = {0.0, 1.0, -0.0};
      r.joints = r.position;
    }
  }
  return records;
}

// The row as the plain printing of each value with std::to_chars, nothing remembered.
std::string reference_row(const TickRecord& r) {
  const double values[11] = {r.t,     r.s,          r.position.x(), r.position.y(), r.position.z(),
                             r.speed, r.joints.x(), r.joints.y(),   r.joints.z(),   r.e,
                             r.e_rate};
  std::string row;
  char text[64];
  for (const double v : values) {
    row.append(text, std::to_chars(text, text + sizeof text, v).ptr);
    row += ',';
  }
  row.append(text, std::to_chars(text, text + sizeof text, r.run).ptr);
  return row + '\n';
}

TEST(CsvRowFormatter, RememberedColumnsGiveTheSameRowsAsPlainPrinting) {
  const std::vector<TickRecord> records = repeating_records(50000, 11);
  steadyfeed::CsvRowFormatter formatter;
  char remembered[steadyfeed::max_csv_row], fresh[steadyfeed::max_csv_row];
  std::size_t copies = 0, joint_copies = 0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const std::size_t a = formatter.format(records[i], remembered);
    const std::size_t b = steadyfeed::format_csv_row(records[i], fresh);
    ASSERT_EQ(std::string(remembered, a), reference_row(records[i])) << "row " << i;
    ASSERT_EQ(std::string(fresh, b), reference_row(records[i])) << "row " << i;
    if (i > 0 && bits(records[i].position.z()) == bits(records[i - 1].position.z())) ++copies;
    if (bits(records[i].joints.x()) == bits(records[i].position.x())) ++joint_copies;
  }
  EXPECT_GT(copies, records.size() / 4);  // the cases under test did occur
  EXPECT_GT(joint_copies, records.size() / 4);
}

// Row counts around the block size and the ring depth: empty, one, partial, exact, many.
class ThreadedCsv : public ::testing::TestWithParam<std::size_t> {};

TEST_P(ThreadedCsv, WritesExactlyTheSingleThreadBytes) {
  const std::vector<TickRecord> records = repeating_records(GetParam(), 7);
  steadyfeed::MemoryOutput out;
  {
    steadyfeed::ThreadedCsvWriter writer(out);
    for (const TickRecord& r : records) writer.on_tick(r);
    writer.finish();
  }
  const std::string expected = single_thread_csv(records);
  ASSERT_EQ(out.text().size(), expected.size());
  EXPECT_TRUE(out.text() == expected);
}

constexpr std::size_t block = steadyfeed::ThreadedCsvWriter::block_rows;
constexpr std::size_t ring = steadyfeed::ThreadedCsvWriter::depth;
INSTANTIATE_TEST_SUITE_P(RowCounts, ThreadedCsv,
                         ::testing::Values(std::size_t{0}, std::size_t{1}, block - 1, block,
                                           block + 1, ring* block, 3 * ring * block + 17));

// A sink that fails once it has taken `limit` bytes, like a full disk.
class FullDisk final : public steadyfeed::ByteSink {
 public:
  explicit FullDisk(std::size_t limit) : limit_(limit) {}
  void write(const char*, std::size_t size) override {
    if (taken_ + size > limit_) throw steadyfeed::OutputError("no space left on device");
    taken_ += size;
  }
  void flush() override {}

 private:
  std::size_t limit_;
  std::size_t taken_ = 0;
};

TEST(ThreadedCsv, AFailingWriteIsReportedNotLost) {
  const std::vector<TickRecord> records = sample_records(10 * ring * block, 3);
  for (const std::size_t limit : {std::size_t{100}, std::size_t{1} << 20}) {
    FullDisk disk(limit);
    bool thrown = false;
    try {
      steadyfeed::ThreadedCsvWriter writer(disk);
      for (const TickRecord& r : records) writer.on_tick(r);
      writer.finish();
    } catch (const steadyfeed::OutputError& e) {
      thrown = true;
      EXPECT_NE(std::string(e.what()).find("no space"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(thrown) << "limit " << limit;
  }
}

TEST(ThreadedCsv, AFailureStaysReportedOnEveryLaterCall) {
  FullDisk disk(steadyfeed::max_csv_row);  // the first block's write fails
  steadyfeed::ThreadedCsvWriter writer(disk);
  const std::vector<TickRecord> records = sample_records(3 * ring * block, 17);
  std::size_t thrown = 0, first = records.size();
  for (std::size_t i = 0; i < records.size(); ++i) {
    try {
      writer.on_tick(records[i]);
    } catch (const steadyfeed::OutputError&) {
      first = std::min(first, i);
      ++thrown;
    }
  }
  // Seen at the latest when the ring is full; from then on every row is refused at once.
  ASSERT_LE(first, (ring + 1) * block);
  EXPECT_EQ(thrown, records.size() - first);
  EXPECT_THROW(writer.finish(), steadyfeed::OutputError);
  EXPECT_THROW(writer.finish(), steadyfeed::OutputError);
}

TEST(ThreadedCsv, TheErrorSurfacesAtFinishForAShortStream) {
  FullDisk disk(steadyfeed::max_csv_row);  // room for the header, not for a block of rows
  steadyfeed::ThreadedCsvWriter writer(disk);
  const std::vector<TickRecord> records = sample_records(100, 5);
  for (const TickRecord& r : records) writer.on_tick(r);  // one partial block: nothing written yet
  EXPECT_THROW(writer.finish(), steadyfeed::OutputError);
}

TEST(ThreadedCsv, RowsAfterFinishAreRejected) {
  steadyfeed::MemoryOutput out;
  steadyfeed::ThreadedCsvWriter writer(out);
  writer.finish();
  EXPECT_THROW(writer.on_tick(TickRecord{}), steadyfeed::OutputError);
  EXPECT_EQ(out.text(), single_thread_csv({}));
}

// A sink that takes its time, like a slow disk or pipe: `delay` per write.
class SlowDisk final : public steadyfeed::ByteSink {
 public:
  explicit SlowDisk(std::chrono::microseconds delay) : delay_(delay) {}
  void write(const char* data, std::size_t size) override {
    std::this_thread::sleep_for(delay_);
    text_.append(data, size);
  }
  void flush() override {}
  const std::string& text() const { return text_; }

 private:
  std::chrono::microseconds delay_;
  std::string text_;
};

// The split follows the slower thread: a slow worker hands formatting to the caller, a slow
// caller (a costly plan) hands it to the worker; the bytes stay the same either way. The disk
// sleeps, per write (two per block), three times what formatting a whole block takes on one
// thread here, measured first, and at least 5 ms; the caller sleeps as long per block, and at
// least 30 ms. So the side made slow stays the slower one under sanitizers and on a loaded
// machine (a fixed 5 ms once lost to formatting under ThreadSanitizer).
TEST(ThreadedCsv, TheShareMovesToTheFasterThread) {
  constexpr int blocks = 30;
  const std::vector<TickRecord> records = repeating_records(blocks * block, 13);
  const auto started = std::chrono::steady_clock::now();
  const std::string expected = single_thread_csv(records);
  const auto per_block = std::chrono::duration_cast<std::chrono::microseconds>(
                             std::chrono::steady_clock::now() - started) /
                         blocks;
  const auto slow = std::max(std::chrono::microseconds(5000), 3 * per_block);
  const auto slow_caller_floor = std::chrono::microseconds(30000);
  {
    SlowDisk disk(slow);
    steadyfeed::ThreadedCsvWriter writer(disk);
    for (const TickRecord& r : records) writer.on_tick(r);
    writer.finish();
    EXPECT_GT(writer.caller_share(), steadyfeed::ThreadedCsvWriter::initial_share + 0.1)
        << "a block takes " << per_block.count() << " us to format";
    EXPECT_TRUE(disk.text() == expected);
  }
  {
    steadyfeed::MemoryOutput out;
    steadyfeed::ThreadedCsvWriter writer(out);
    for (std::size_t i = 0; i < records.size(); ++i) {
      if (i % block == 0) std::this_thread::sleep_for(std::max(slow, slow_caller_floor));
      writer.on_tick(records[i]);
    }
    writer.finish();
    EXPECT_LT(writer.caller_share(), steadyfeed::ThreadedCsvWriter::initial_share - 0.1)
        << "a block takes " << per_block.count() << " us to format";
    EXPECT_TRUE(out.text() == expected);
  }
}

TEST(ThreadedCsv, AbandonedWithoutFinishStopsCleanly) {
  // Destroyed with blocks queued (an exception unwinding planner_cli): must join, not hang.
  steadyfeed::MemoryOutput out;
  const std::vector<TickRecord> records = sample_records(3 * block + 5, 9);
  {
    steadyfeed::ThreadedCsvWriter writer(out);
    for (const TickRecord& r : records) writer.on_tick(r);
  }
  // What was written is a prefix of the full stream, ending at a block boundary.
  const std::string full = single_thread_csv(records);
  ASSERT_LE(out.text().size(), full.size());
  EXPECT_EQ(full.compare(0, out.text().size(), out.text()), 0);
  const auto rows = std::count(out.text().begin(), out.text().end(), '\n') - 1;  // - header
  EXPECT_GE(rows, 0);
  EXPECT_EQ(rows % static_cast<long>(block), 0) << rows << " rows";
}

}  // namespace
