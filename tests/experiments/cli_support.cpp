#include "cli_support.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace brickyard::testing {

#ifdef BRICKYARD_MPIEXEC
int mpirun(int ranks, const std::vector<std::string>& args, const std::filesystem::path& err) {
  const char* asan = std::getenv("ASAN_OPTIONS");
  std::string command = "ASAN_OPTIONS='" + std::string(asan != nullptr ? std::string(asan) + ":" : "") +
                        "detect_leaks=0' OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 timeout 120 '" +
                        std::string(BRICKYARD_MPIEXEC) + "' -n " + std::to_string(ranks) + " --oversubscribe '" +
                        brickyard_binary() + "'";
  for (const std::string& a : args) command += " '" + a + "'";
  command += " >/dev/null 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
#endif

std::string brickyard_binary() { return std::string(BRICKYARD_BINARY_DIR) + "/brickyard"; }

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TempDir::TempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "brickyard-test-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string TempDir::write(const std::string& name, const std::string& text) const {
  const auto file = path_ / name;
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary) << text;
  return file.string();
}

CommandResult run_brickyard(const std::vector<std::string>& args, const std::string& cwd,
                            const std::function<bool(int, const std::string&)>& while_running) {
  TempDir capture;
  const std::string out_path = (capture.path() / "stdout").string();
  const std::string err_path = (capture.path() / "stderr").string();
  std::vector<std::string> argv_strings{brickyard_binary()};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_strings) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  // glibc >= 2.29 (Debian 12 has 2.36) can set the child's working directory without a shell.
  if (!cwd.empty()) posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("posix_spawn " + argv_strings[0] + " failed");

  int status = 0;
  if (while_running) {
    bool watching = true;
    while (true) {
      const pid_t done = waitpid(pid, &status, watching ? WNOHANG : 0);
      if (done == pid) break;
      if (watching) {
        watching = while_running(pid, read_file(err_path));
        if (watching) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
  } else {
    waitpid(pid, &status, 0);
  }
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = read_file(out_path);
  result.err = read_file(err_path);
  return result;
}

std::string result_files_without_wall_times(const std::filesystem::path& dir) {
  auto summary = nlohmann::ordered_json::parse(read_file(dir / "summary.json"));
  for (auto& p : summary["points"]) {
    p["metrics"].erase("sim_wall_s");
    if (p.contains("metrics_ci95")) p["metrics_ci95"].erase("sim_wall_s");
    if (p.contains("per_seed")) {
      for (auto& s : p["per_seed"]) s["metrics"].erase("sim_wall_s");
    }
  }
  return summary.dump(2) + "\n" + read_file(dir / "frames.csv");
}

std::string expect_input_error(const CommandResult& r) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  return r.err.substr(0, r.err.find('\n'));
}

}  // namespace brickyard::testing
