#include "direct_file_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <new>

#include "steadyfeed/io/setpoint_writer.hpp"

namespace steadyfeed::detail {

namespace {

bool set_direct(int fd, bool on) noexcept {
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0) return false;
  return ::fcntl(fd, F_SETFL, on ? (flags | O_DIRECT) : (flags & ~O_DIRECT)) == 0;
}

}  // namespace

OutputError write_error(const std::string& name, int error) {
  return OutputError("cannot write output '" + name + "': " + std::strerror(error));
}

// A file system may still refuse an O_DIRECT write (EINVAL), and after a short one the offset
// need not be aligned any more: either way the rest of the file goes through the page cache, so
// the stream goes on and a full disk is still reported by the buffered write that follows.
int write_fully(int fd, const char* data, std::size_t size, bool& direct) noexcept {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno != EINVAL || !direct) return errno;
      if (!set_direct(fd, false)) return errno;
      direct = false;
      continue;
    }
    if (n == 0) return EIO;  // write(2) made no progress and gave no reason
    data += n;
    size -= static_cast<std::size_t>(n);
    if (size > 0 && direct) {
      if (!set_direct(fd, false)) return errno;
      direct = false;
    }
  }
  return 0;
}

void DirectFileWriter::FreeDeleter::operator()(char* p) const noexcept {
  std::free(p);
}

std::unique_ptr<DirectFileWriter> DirectFileWriter::start(int fd, const std::string& name) {
  if (!set_direct(fd, true)) return nullptr;
  try {
    return std::unique_ptr<DirectFileWriter>(new DirectFileWriter(fd, name));
  } catch (...) {
    set_direct(fd, false);
    throw;
  }
}

DirectFileWriter::DirectFileWriter(int fd, std::string name) : fd_(fd), name_(std::move(name)) {
  for (Buffer& buffer : buffers_) {
    buffer.reset(static_cast<char*>(std::aligned_alloc(alignment, chunk_size)));
    if (!buffer) throw std::bad_alloc();
  }
  thread_ = std::thread([this] { work(); });
}

DirectFileWriter::~DirectFileWriter() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void DirectFileWriter::write(const char* data, std::size_t size) {
  if (finished_) throw OutputError("output '" + name_ + "' is closed");
  while (size > 0) {
    const std::size_t n = std::min(size, chunk_size - used_);
    std::memcpy(buffers_[filling_].get() + used_, data, n);
    used_ += n;
    data += n;
    size -= n;
    if (used_ == chunk_size) submit();
  }
}

void DirectFileWriter::submit() {
  std::unique_lock<std::mutex> lock(mutex_);
  wait_idle(lock);
  pending_ = buffers_[filling_].get();
  lock.unlock();
  changed_.notify_all();
  filling_ ^= 1;
  used_ = 0;
}

void DirectFileWriter::wait_idle(std::unique_lock<std::mutex>& lock) {
  changed_.wait(lock, [this] { return pending_ == nullptr; });
  if (error_ != 0) throw write_error(name_, error_);
}

void DirectFileWriter::finish() {
  if (finished_) return;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    wait_idle(lock);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
  finished_ = true;
  // The whole blocks still direct, the rest through the page cache: O_DIRECT lengths must be
  // multiples of the block size.
  const char* data = buffers_[filling_].get();
  const std::size_t whole = used_ / alignment * alignment;
  int error = write_fully(fd_, data, whole, direct_);
  if (error == 0 && direct_) {
    if (set_direct(fd_, false))
      direct_ = false;
    else
      error = errno;
  }
  if (error == 0) error = write_fully(fd_, data + whole, used_ - whole, direct_);
  used_ = 0;
  if (error != 0) throw write_error(name_, error);
}

void DirectFileWriter::work() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [this] { return pending_ != nullptr || stop_; });
    if (stop_) return;
    const char* chunk = pending_;
    lock.unlock();
    const int error = error_ == 0 ? write_fully(fd_, chunk, chunk_size, direct_) : 0;
    lock.lock();
    if (error_ == 0) error_ = error;
    pending_ = nullptr;
    changed_.notify_all();
  }
}

}  // namespace steadyfeed::detail
