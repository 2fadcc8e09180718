#pragma once
// What the planner_cli tests share: a scratch folder per test process, whole-file reads and
// writes, and running the program with its output streams captured.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>

namespace steadyfeed::test {

// A folder that is removed with everything in it when the test process exits. The corpus runs
// write gigabytes of setpoints; left behind, a few hundred runs of the suite fill the disk.
// STEADYFEED_KEEP_SCRATCH=1 keeps it, to look at what a failing test wrote.
class ScratchFolder {
 public:
  explicit ScratchFolder(std::filesystem::path dir) : dir_(std::move(dir)) {
    std::filesystem::create_directories(dir_);
  }
  ~ScratchFolder() {
    if (std::getenv("STEADYFEED_KEEP_SCRATCH") != nullptr) return;
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const std::filesystem::path& path() const { return dir_; }

 private:
  std::filesystem::path dir_;
};

// A folder under the system's temporary directory for this process and `name`, made on first
// use and removed at exit.
inline std::filesystem::path scratch_dir(const std::string& name) {
  static std::map<std::string, ScratchFolder> folders;
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  return folders.try_emplace(name, dir).first->second.path();
}

// The whole file as bytes ("" when it cannot be read).
inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Replaces the file with `text`.
inline void write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// Exit code and captured output of one planner_cli run.
struct CliResult {
  int code = -1;
  std::string out, err;
};

// Runs `program` with `args` (shell words), standard output and error captured through files
// in `dir`.
inline CliResult run_cli(const std::string& program, const std::string& args,
                         const std::filesystem::path& dir) {
  const std::filesystem::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string command =
      "'" + program + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(out), read_file(err)};
}

}  // namespace steadyfeed::test
