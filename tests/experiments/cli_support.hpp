#pragma once
// Running the built `brickyard` binary from tests: arguments in, exit code, stdout and stderr out.
#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace brickyard::testing {

struct CommandResult {
  int exit_code{-1};  // the exit status, or 128 + signal
  std::string out;
  std::string err;
};

// The brickyard binary of this build.
std::string brickyard_binary();

// Runs brickyard with `args` (no shell) in `cwd` (empty: the current directory). `while_running`, when given, is
// called every 10 ms with the process id and the stderr read so far until it returns false or the process ends.
CommandResult run_brickyard(const std::vector<std::string>& args, const std::string& cwd = {},
                            const std::function<bool(int pid, const std::string& err)>& while_running = {});

#ifdef BRICKYARD_MPIEXEC
// `brickyard ARGS` under mpirun with `ranks` ranks (root allowed, as in CI containers, and more ranks than cores):
// its exit status, stdout discarded, stderr into `err`. In a sanitizer build the ranks do not check for leaks: Open
// MPI's plugins keep allocations past MPI_Finalize and are unloaded before LeakSanitizer looks, so their frames have
// no module a suppression could name (address and undefined-behaviour checks stay on).
int mpirun(int ranks, const std::vector<std::string>& args, const std::filesystem::path& err);
#endif

// A fresh directory under the system temporary directory, removed with everything in it on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  // Writes `text` to path()/name and returns the full path.
  std::string write(const std::string& name, const std::string& text) const;

 private:
  std::filesystem::path path_;
};

std::string read_file(const std::filesystem::path& path);

// The lines of a text.
std::vector<std::string> lines_of(const std::string& text);

// A successful run's stdout, which must be one JSON document and nothing else (parse refuses trailing text). Json is
// nlohmann::json or nlohmann::ordered_json.
template <class Json>
Json parse_stdout(const CommandResult& r) {
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return Json::parse(r.out);
}

// DIR/summary.json without the wall times (every point's metrics.sim_wall_s, the one value that may differ between
// runs), then DIR/frames.csv: what two runs of one experiment must write byte for byte.
std::string result_files_without_wall_times(const std::filesystem::path& dir);

// Bad input: exit 2, nothing on stdout, exactly one line on stderr; returns that line.
std::string expect_input_error(const CommandResult& r);

}  // namespace brickyard::testing
