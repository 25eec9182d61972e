#include "experiments/plot_call.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <vector>

#include "experiments/commands.hpp"

namespace brickyard {

namespace {
constexpr const char* kPython = "/usr/bin/python3";
}  // namespace

std::string find_plot_script() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(kPython, ec)) {
    throw InputError(std::string("--plot: expected ") + kPython +
                     " (Debian's python3 with python3-matplotlib), got none");
  }
  const fs::path source = fs::path(BRICKYARD_SOURCE_DIR) / "plot" / "all.py";
  if (fs::is_regular_file(source, ec)) return source.string();
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path installed = exe.parent_path() / ".." / "share" / "brickyard" / "plot" / "all.py";
  if (!ec && fs::is_regular_file(installed, ec)) return installed.lexically_normal().string();
  throw InputError("--plot: expected plot/all.py at " + source.string() + " or " + installed.string() +
                   ", got neither");
}

int run_plot_script(const std::string& script, const std::string& results_dir, const std::string& out_dir) {
  std::cerr << "plotting: " << kPython << " " << script << " " << results_dir << " " << out_dir << std::endl;
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("--plot: fork failed");
  if (pid == 0) {
    std::vector<std::string> args{kPython, script, results_dir, out_dir};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(kPython, argv.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("--plot: waitpid failed");
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return 0;
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 1;
  if (code == 77) std::cerr << "--plot: matplotlib is missing: install python3-matplotlib" << std::endl;
  std::cerr << "--plot: plot/all.py failed (exit code " << code << "); the results are written" << std::endl;
  return code == 77 ? 2 : code;
}

}  // namespace brickyard
