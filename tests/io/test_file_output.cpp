// FileOutput's two modes: the bytes on disk equal the bytes written, whatever the sizes of the
// writes and wherever the 4 MiB chunks of direct mode end; write errors from the direct mode's
// thread reach the caller; flush() and discard() keep their meaning.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "steadyfeed/io/setpoint_writer.hpp"

namespace {

using steadyfeed::FileOutput;
using steadyfeed::FileWriteMode;
using steadyfeed::OutputError;

constexpr std::size_t chunk = std::size_t{4} << 20;  // direct mode's write size [bytes]

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "steadyfeed_" + std::to_string(::getpid()) + "_" + name;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Whether the file system under `path` takes O_DIRECT, asked independently of FileOutput.
bool accepts_direct(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_DIRECT, 0644);
  if (fd < 0) return false;
  ::close(fd);
  std::remove(path.c_str());
  return true;
}

// `size` bytes of varied text, so that a misplaced or repeated block shows.
std::string pattern(std::size_t size, unsigned seed) {
  std::mt19937 rng(seed);
  std::string s(size, '\0');
  for (char& c : s) c = static_cast<char>('!' + rng() % 90);
  return s;
}

// Writes `text` through a FileOutput in pieces of random length up to `max_piece`.
void write_in_pieces(FileOutput& out, const std::string& text, std::size_t max_piece,
                     unsigned seed) {
  std::mt19937 rng(seed);
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t n = std::min<std::size_t>(text.size() - at, 1 + rng() % max_piece);
    out.write(text.data() + at, n);
    at += n;
  }
}

TEST(FileOutput, DirectModeWritesEveryByteAtEveryChunkBoundary) {
  const std::string path = temp_path("direct.bin");
  const bool direct = accepts_direct(path);
  for (const std::size_t size :
       {std::size_t{0}, std::size_t{1}, std::size_t{4095}, std::size_t{4096}, std::size_t{4097},
        chunk - 1, chunk, chunk + 1, 2 * chunk, 3 * chunk + 4096 + 17}) {
    const std::string text = pattern(size, static_cast<unsigned>(size));
    for (const std::size_t piece : {std::size_t{7}, std::size_t{200000}, 3 * chunk}) {
      {
        FileOutput out(path, FileWriteMode::direct);
        EXPECT_EQ(out.direct(), direct) << "O_DIRECT accepted by the file system: " << direct;
        write_in_pieces(out, text, piece, static_cast<unsigned>(piece));
        out.close();
        EXPECT_EQ(out.bytes(), size);
      }
      const std::string back = read_file(path);
      ASSERT_EQ(back.size(), size) << "pieces of up to " << piece;
      EXPECT_TRUE(back == text) << size << " bytes in pieces of up to " << piece;
    }
  }
  std::remove(path.c_str());
}

TEST(FileOutput, BufferedModeNeverGoesDirect) {
  const std::string path = temp_path("buffered.bin");
  const std::string text = pattern(chunk + 5, 3);
  {
    FileOutput out(path);
    EXPECT_FALSE(out.direct());
    write_in_pieces(out, text, 100000, 4);
    out.close();
  }
  EXPECT_TRUE(read_file(path) == text);
  std::remove(path.c_str());
}

TEST(FileOutput, DeviceIsNeverDirect) {
  FileOutput out("/dev/null", FileWriteMode::direct);
  EXPECT_FALSE(out.direct());
  const std::string text = pattern(chunk + 1, 5);
  out.write(text.data(), text.size());
  out.close();
  EXPECT_EQ(out.bytes(), text.size());
}

TEST(FileOutput, FlushInDirectModeWritesEverythingAndGoesOnBuffered) {
  const std::string path = temp_path("flush.bin");
  const std::string first = pattern(chunk + 4096 + 3, 6), second = pattern(chunk + 11, 7);
  {
    FileOutput out(path, FileWriteMode::direct);
    write_in_pieces(out, first, 300000, 8);
    out.flush();
    EXPECT_FALSE(out.direct());
    EXPECT_TRUE(read_file(path) == first) << "flush() left bytes behind";
    write_in_pieces(out, second, 300000, 9);
    out.close();
  }
  EXPECT_TRUE(read_file(path) == first + second);
  std::remove(path.c_str());
}

TEST(FileOutput, DiscardInDirectModeRemovesTheFile) {
  const std::string path = temp_path("discard.bin");
  {
    FileOutput out(path, FileWriteMode::direct);
    const std::string text = pattern(2 * chunk + 100, 10);
    out.write(text.data(), text.size());
    out.discard();
  }
  EXPECT_FALSE(std::ifstream(path).good());
}

// A file-size limit makes write(2) fail with EFBIG part-way, as a full disk does (ENOSPC), but
// at a chosen size. The error must come out of write() or close(), naming the file.
class FileOutputLimit : public ::testing::TestWithParam<FileWriteMode> {
 protected:
  void SetUp() override {
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved_), 0);
    previous_ = std::signal(SIGXFSZ, SIG_IGN);  // else the limit kills the process
    rlimit limit = saved_;
    limit.rlim_cur = limit_bytes;
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limit), 0);
  }
  void TearDown() override {
    ::setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, previous_);
  }
  static constexpr rlim_t limit_bytes = (rlim_t{5} << 20) + 123;
  rlimit saved_{};
  void (*previous_)(int) = SIG_DFL;
};

TEST_P(FileOutputLimit, WriteErrorReachesTheCaller) {
  const std::string path = temp_path("limit.bin");
  const std::string text = pattern(3 * chunk, 11);
  std::string message;
  try {
    FileOutput out(path, GetParam());
    write_in_pieces(out, text, 100000, 12);
    out.close();
  } catch (const OutputError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("cannot write output"), std::string::npos) << message;
  std::remove(path.c_str());
}

TEST_P(FileOutputLimit, StreamBelowTheLimitIsComplete) {
  const std::string path = temp_path("below.bin");
  const std::string text = pattern(static_cast<std::size_t>(limit_bytes), 13);
  {
    FileOutput out(path, GetParam());
    write_in_pieces(out, text, 100000, 14);
    out.close();
  }
  EXPECT_TRUE(read_file(path) == text);
  std::remove(path.c_str());
}

INSTANTIATE_TEST_SUITE_P(Modes, FileOutputLimit,
                         ::testing::Values(FileWriteMode::buffered, FileWriteMode::direct),
                         [](const auto& info) {
                           return info.param == FileWriteMode::direct ? "direct" : "buffered";
                         });

}  // namespace
