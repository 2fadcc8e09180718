#include "steadyfeed/io/setpoint_writer.hpp"

#include "direct_file_writer.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <utility>

namespace steadyfeed {

namespace {

std::string system_message(const std::string& what, const std::string& name, int error) {
  return what + " '" + name + "': " + std::strerror(error);
}

void put_le64(char* p, double value) noexcept {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  for (int i = 0; i < 8; ++i) p[i] = static_cast<char>((bits >> (8 * i)) & 0xffu);
}

void put_le32(std::string& out, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xffu));
}

}  // namespace

FileOutput::FileOutput(int fd, std::string name, bool owned)
    : fd_(fd), owned_(owned), name_(std::move(name)), buffer_(buffer_size, '\0') {}

FileOutput::FileOutput(const std::string& path, FileWriteMode mode) : FileOutput(-1, path, true) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw OutputError(system_message("cannot open output", path, errno));
  // Only a regular file may be removed after an error, never a device such as /dev/null.
  struct stat info;
  removable_ = ::fstat(fd_, &info) == 0 && S_ISREG(info.st_mode);
  // The delegated constructor has run, so the destructor closes fd_ if this throws.
  if (mode == FileWriteMode::direct && removable_)
    direct_ = detail::DirectFileWriter::start(fd_, name_);
}

FileOutput FileOutput::standard_output() {
  return FileOutput(STDOUT_FILENO, "-", false);
}

FileOutput::FileOutput(FileOutput&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      owned_(other.owned_),
      removable_(other.removable_),
      name_(std::move(other.name_)),
      buffer_(std::move(other.buffer_)),
      used_(std::exchange(other.used_, 0)),
      bytes_(other.bytes_),
      direct_(std::move(other.direct_)) {}

FileOutput::~FileOutput() {
  direct_.reset();  // its thread may still be writing to fd_
  if (fd_ >= 0 && owned_) ::close(fd_);
}

void FileOutput::write_all(const char* data, std::size_t size) {
  bool direct = false;
  if (const int error = detail::write_fully(fd_, data, size, direct))
    throw detail::write_error(name_, error);
}

void FileOutput::write(const char* data, std::size_t size) {
  if (fd_ < 0) throw OutputError("output '" + name_ + "' is closed");
  bytes_ += size;
  if (direct_) {
    direct_->write(data, size);
    return;
  }
  if (used_ + size > buffer_.size()) {
    flush();
    if (size >= buffer_.size()) {
      write_all(data, size);
      return;
    }
  }
  std::memcpy(&buffer_[used_], data, size);
  used_ += size;
}

void FileOutput::flush() {
  if (direct_) {
    // finish() has written everything or failed; either way the stream is buffered from here.
    const std::unique_ptr<detail::DirectFileWriter> direct = std::move(direct_);
    direct->finish();
  }
  if (used_ == 0) return;
  const std::size_t n = used_;
  used_ = 0;
  write_all(buffer_.data(), n);
}

void FileOutput::close() {
  if (fd_ < 0) return;
  flush();
  if (owned_) {
    const int fd = std::exchange(fd_, -1);
    if (::close(fd) != 0) throw OutputError(system_message("cannot close output", name_, errno));
  } else {
    fd_ = -1;
  }
}

void FileOutput::discard() noexcept {
  direct_.reset();
  if (!owned_) return;
  if (fd_ >= 0) ::close(std::exchange(fd_, -1));
  used_ = 0;
  if (removable_) ::unlink(name_.c_str());
  removable_ = false;
}

std::size_t format_csv_row(const TickRecord& r, char* out) noexcept {
  CsvRowFormatter formatter;
  return formatter.format(r, out);
}

std::size_t CsvRowFormatter::format(const TickRecord& r, char* out) noexcept {
  return format(setpoint_values(r), r.run, out);
}

std::size_t CsvRowFormatter::format(const SetpointValues& values, std::uint64_t run,
                                    char* out) noexcept {
  constexpr std::size_t first_joint = 6, first_position = 2;
  // The longest row up to its last double column, plus write_shortest()'s room there.
  static_assert((std::tuple_size_v<SetpointValues> - 1) * (shortest_double_max + 1) +
                    shortest_double_room <=
                max_csv_row);
  // Texts the previous row printed, saved now that its stores are long done.
  for (Column& column : columns_) {
    if (column.from) std::memcpy(column.text, column.from, copied);
    column.from = nullptr;
  }
  char* p = out;
  for (std::size_t k = 0; k < values.size(); ++k) {
    std::uint64_t bits;
    std::memcpy(&bits, &values[k], sizeof bits);
    Column& column = columns_[k];
    if (bits == column.bits) {
      std::memcpy(p, column.text, copied);
    } else {
      // A joint equal to its Cartesian coordinate (a Cartesian machine) takes that column's text,
      // printed a few columns ago; anything else is printed.
      const Column* same = nullptr;
      if (k >= first_joint && k < first_joint + 3) {
        const Column& position = columns_[k - first_joint + first_position];
        if (bits == position.bits) same = &position;
      }
      if (same) {
        // This row's text may be fewer than `copied` bytes back: the ranges can overlap.
        std::memmove(p, same->from ? same->from : same->text, copied);
        column.size = same->size;
      } else {
        column.size = static_cast<std::uint32_t>(write_shortest(p, values[k]) - p);
      }
      column.bits = bits;
      column.from = p;
    }
    p += column.size;
    *p++ = ',';
  }
  p = std::to_chars(p, p + 24, run).ptr;
  *p++ = '\n';
  return static_cast<std::size_t>(p - out);
}

CsvWriter::CsvWriter(ByteSink& out) : out_(&out) {
  std::string header;
  for (const char* name : setpoint_columns) {
    if (!header.empty()) header += ',';
    header += name;
  }
  header += '\n';
  out_->write(header.data(), header.size());
}

void CsvWriter::on_tick(const TickRecord& record) {
  out_->write(row_, formatter_.format(record, row_));
}

std::string binary_header() {
  std::string h(binary_magic, sizeof binary_magic);
  put_le32(h, binary_version);
  put_le32(h, static_cast<std::uint32_t>(setpoint_columns.size()));
  std::string names;
  for (const char* name : setpoint_columns) {
    names += name;
    names.push_back('\0');
  }
  std::size_t size = h.size() + 4 + names.size();
  size = (size + 7) / 8 * 8;
  put_le32(h, static_cast<std::uint32_t>(size));
  h += names;
  h.resize(size, '\0');
  return h;
}

BinaryWriter::BinaryWriter(ByteSink& out) : out_(&out) {
  const std::string header = binary_header();
  out_->write(header.data(), header.size());
}

void BinaryWriter::on_tick(const TickRecord& r) {
  char buffer[8 * setpoint_columns.size()];
  const SetpointValues values = setpoint_values(r);
  for (std::size_t i = 0; i < values.size(); ++i) put_le64(buffer + 8 * i, values[i]);
  put_le64(buffer + 8 * values.size(), static_cast<double>(r.run));
  out_->write(buffer, sizeof buffer);
}

}  // namespace steadyfeed
