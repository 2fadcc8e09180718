#pragma once
// Writing the setpoint stream: CSV text or packed little-endian doubles, through a buffered
// byte sink that reports every write error (a full disk must never leave a silently short file).
// Planning-time I/O; rows are formatted into a fixed buffer, without allocation per row.
//
// Example:
//   steadyfeed::FileOutput out("setpoints.csv");  // or FileOutput::standard_output()
//   steadyfeed::CsvWriter writer(out);             // writes the header line
//   ... writer.on_tick(record) for each tick ...
//   out.close();                                   // throws OutputError if anything failed
//
// CSV: header `t,s,x,y,z,v,q1,q2,q3,e,e_rate,run`, one line per tick, '\n' line ends, numbers in
// the shortest form that reads back to the same double (the bytes of std::to_chars, written by
// write_shortest()), run as an integer.
//
// Binary layout (all little-endian):
//   offset 0   8 bytes   magic "SFDSETPT"
//   offset 8   uint32    format version, 1
//   offset 12  uint32    column count N (12 today)
//   offset 16  uint32    header size H in bytes: offset of the first record, a multiple of 8
//   offset 20  ...       N column names, ASCII, each terminated by one NUL byte, in record order
//   ...        ...       zero bytes up to offset H
//   offset H   records   N float64 (IEEE 754 binary64) per tick, columns in header order; the run
//                        index is stored as a float64 holding an integer.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "steadyfeed/io/shortest_double.hpp"

#include "steadyfeed/io/program.hpp"

namespace steadyfeed {

// Columns of the stream, in order.
inline constexpr std::array<const char*, 12> setpoint_columns = {
    "t", "s", "x", "y", "z", "v", "q1", "q2", "q3", "e", "e_rate", "run"};

// Longest CSV row format_csv_row() writes, line end included [bytes].
inline constexpr std::size_t max_csv_row = setpoint_columns.size() * 32;

// Magic bytes at the start of a binary stream.
inline constexpr char binary_magic[8] = {'S', 'F', 'D', 'S', 'E', 'T', 'P', 'T'};
// Version of the binary layout.
inline constexpr std::uint32_t binary_version = 1;

// A write to the output failed (disk full, closed pipe, missing directory).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where formatted bytes go. write() may buffer; flush() and close() report errors by throwing.
class ByteSink {
 public:
  virtual ~ByteSink() = default;
  // Appends bytes. Throws OutputError.
  virtual void write(const char* data, std::size_t size) = 0;
  // Hands buffered bytes to the system. Throws OutputError.
  virtual void flush() = 0;
};

namespace detail {
class DirectFileWriter;
}

// How FileOutput hands bytes to a regular file.
enum class FileWriteMode : std::uint8_t {
  buffered,  // write(2) through the page cache
  // O_DIRECT writes of 4 MiB aligned chunks from a background thread, bypassing the page cache:
  // for streams of gigabytes, whose copy into the cache would otherwise cost about a core-second
  // per 500 MB. Falls back to buffered where the file system refuses O_DIRECT, and for devices.
  direct,
};

// A file (or standard output) written through a fixed buffer with POSIX write(2), every call's
// result checked.
class FileOutput final : public ByteSink {
 public:
  // Buffer size [bytes].
  static constexpr std::size_t buffer_size = 1 << 16;

  // Creates or truncates `path`. Throws OutputError naming the path and the system error.
  explicit FileOutput(const std::string& path, FileWriteMode mode = FileWriteMode::buffered);
  // Standard output (descriptor 1); it is flushed but not closed by close().
  static FileOutput standard_output();
  // Closes without throwing if close() was not called (errors are then lost).
  ~FileOutput() override;
  FileOutput(FileOutput&& other) noexcept;
  FileOutput& operator=(FileOutput&&) = delete;
  FileOutput(const FileOutput&) = delete;
  FileOutput& operator=(const FileOutput&) = delete;

  void write(const char* data, std::size_t size) override;
  // In direct mode this writes everything and goes on buffered, since O_DIRECT needs aligned
  // offsets.
  void flush() override;
  // Flushes and closes; throws OutputError if that or any earlier write failed.
  void close();
  // Closes and removes the file (after an error) if it is a regular file; never removes a device
  // or standard output.
  void discard() noexcept;
  // Name for messages ("-" for standard output).
  const std::string& name() const noexcept { return name_; }
  // Bytes handed to write() so far [bytes].
  std::uint64_t bytes() const noexcept { return bytes_; }
  // True when direct mode was asked for and the file system accepted O_DIRECT (until flush()).
  bool direct() const noexcept { return direct_ != nullptr; }

 private:
  FileOutput(int fd, std::string name, bool owned);
  void write_all(const char* data, std::size_t size);

  int fd_ = -1;
  bool owned_ = false;
  bool removable_ = false;  // a regular file opened by us
  std::string name_;
  std::string buffer_;
  std::size_t used_ = 0;
  std::uint64_t bytes_ = 0;
  std::unique_ptr<detail::DirectFileWriter> direct_;  // direct mode's writer, or null
};

// Collects the bytes in memory (tests, benchmarks).
class MemoryOutput final : public ByteSink {
 public:
  void write(const char* data, std::size_t size) override { text_.append(data, size); }
  void flush() override {}
  // Everything written.
  const std::string& text() const noexcept { return text_; }
  // Forgets what was written, keeping the capacity.
  void clear() noexcept { text_.clear(); }

 private:
  std::string text_;
};

// The double columns of a record in stream order: t [s], s, x, y, z [mm], v [mm/s], q1, q2,
// q3, e [mm], e_rate [mm/s]; the run index, the last column, is kept apart as an integer.
using SetpointValues = std::array<double, setpoint_columns.size() - 1>;
inline SetpointValues setpoint_values(const TickRecord& r) noexcept {
  return {r.t,     r.s,          r.position.x(), r.position.y(), r.position.z(),
          r.speed, r.joints.x(), r.joints.y(),   r.joints.z(),   r.e,
          r.e_rate};
}

// Formats one CSV row with its '\n' into `out` (at least max_csv_row bytes); returns its length.
std::size_t format_csv_row(const TickRecord& record, char* out) noexcept;

// Formats CSV rows of one stream, in order, exactly as format_csv_row() does. It remembers each
// column's last value and text: printing costs more than planning a row, and in a stream many
// values repeat the row above (z within a layer, the cruise speed), or, on a Cartesian machine,
// the joints repeat x, y, z; those are copied, bit-identical values only, so -0 stays "-0".
// A value printed is printed straight into the row, and its text is saved from there at the
// start of the next call (copying it at once would wait for the bytes just stored): so the row
// a call wrote must stay unchanged until the next call. Writing it out and reusing the buffer
// afterwards is fine.
class CsvRowFormatter {
 public:
  // Formats the row of `values` and `run` into `out` (at least max_csv_row bytes); returns its
  // length, '\n' included [bytes].
  std::size_t format(const SetpointValues& values, std::uint64_t run, char* out) noexcept;
  // The same for a record.
  std::size_t format(const TickRecord& record, char* out) noexcept;

 private:
  // Bytes of a column's text copied into a row: any shortest double fits, and copying all of
  // them is cheaper than copying `size`.
  static constexpr std::size_t copied = 32;
  static_assert(copied >= shortest_double_max && copied <= shortest_double_room);
  // The last value of a column and its text: in `text`, or still in the previous row at `from`.
  // Starts as 0.0, printed "0".
  struct Column {
    std::uint64_t bits = 0;
    std::uint32_t size = 1;
    const char* from = nullptr;
    char text[copied] = {'0'};
  };
  std::array<Column, std::tuple_size_v<SetpointValues>> columns_;
};

// Writes the CSV header at construction and one row per tick.
class CsvWriter final : public TickSink {
 public:
  explicit CsvWriter(ByteSink& out);
  void on_tick(const TickRecord& record) override;

 private:
  ByteSink* out_;
  CsvRowFormatter formatter_;
  char row_[max_csv_row];
};

// Writes the binary header at construction and one record of N float64 per tick.
class BinaryWriter final : public TickSink {
 public:
  explicit BinaryWriter(ByteSink& out);
  void on_tick(const TickRecord& record) override;

 private:
  ByteSink* out_;
};

// The binary header for the current columns (layout above).
std::string binary_header();

}  // namespace steadyfeed
