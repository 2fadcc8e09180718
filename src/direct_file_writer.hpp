#pragma once
// FileOutput's direct mode (private to steadyfeed::io): bytes are gathered into large aligned
// chunks and written with O_DIRECT by a background thread, so that a stream of gigabytes is not
// copied into the page cache first. That copy is system time on the writing core (about 2 s per
// GB here, measured with dd), while an O_DIRECT write is DMA from our buffer and the thread
// only sleeps until the device is done.

#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "steadyfeed/io/setpoint_writer.hpp"

namespace steadyfeed::detail {

// Writes all `size` bytes at the descriptor's offset; returns 0, or the errno of the failure
// (EIO for a write that makes no progress, so that nothing loops forever). `direct` says
// whether O_DIRECT is on; it is turned off, and the rest written through the page cache, when
// the file system refuses an O_DIRECT write or after a short one. Shared by both FileOutput
// modes so that they fail the same way.
int write_fully(int fd, const char* data, std::size_t size, bool& direct) noexcept;

// The OutputError both FileOutput modes throw for errno `error` writing output `name`.
OutputError write_error(const std::string& name, int error);

// Writes one regular file from its current offset 0 with O_DIRECT (see above). Not thread-safe:
// one producer calls write() and finish().
class DirectFileWriter {
 public:
  // Bytes per O_DIRECT write: a few device requests (4 MiB is vda's largest here) [bytes].
  static constexpr std::size_t chunk_size = std::size_t{4} << 20;
  // Alignment of buffers, offsets and lengths of O_DIRECT writes: the largest logical block
  // size of common devices [bytes].
  static constexpr std::size_t alignment = 4096;

  // Switches `fd` (a regular file at offset 0, owned by the caller) to O_DIRECT and starts the
  // thread; returns null, leaving `fd` as it was, when the file system refuses O_DIRECT.
  static std::unique_ptr<DirectFileWriter> start(int fd, const std::string& name);
  // Stops the thread; bytes not yet written by finish() are dropped.
  ~DirectFileWriter();
  DirectFileWriter(const DirectFileWriter&) = delete;
  DirectFileWriter& operator=(const DirectFileWriter&) = delete;

  // Appends bytes. Throws OutputError if an earlier chunk failed to write.
  void write(const char* data, std::size_t size);
  // Writes every byte (the last partial block without O_DIRECT), clears O_DIRECT on the
  // descriptor and stops the thread. Throws OutputError.
  void finish();

 private:
  DirectFileWriter(int fd, std::string name);
  struct FreeDeleter {
    void operator()(char* p) const noexcept;
  };
  using Buffer = std::unique_ptr<char[], FreeDeleter>;

  // Hands the filled buffer to the thread once it is idle; continues in the other buffer.
  void submit();
  // Waits until the thread has written what it was given; throws its error.
  void wait_idle(std::unique_lock<std::mutex>& lock);
  void work();

  int fd_;
  std::string name_;
  Buffer buffers_[2];
  int filling_ = 0;        // buffer the producer fills
  std::size_t used_ = 0;   // bytes in it
  bool finished_ = false;  // finish() ran
  bool direct_ = true;     // O_DIRECT still on: the thread's while it writes, else finish()'s

  std::mutex mutex_;
  std::condition_variable changed_;
  const char* pending_ = nullptr;  // chunk handed to the thread, under mutex_
  bool stop_ = false;              // under mutex_
  int error_ = 0;                  // errno of the first failed write, under mutex_
  std::thread thread_;             // started last
};

}  // namespace steadyfeed::detail
