#include "experiments/cli.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <system_error>

#include "core/trace.hpp"
#include "experiments/commands.hpp"

namespace brickyard {

bool parse_command_line(const CommandSpec& spec, po::options_description& options,
                        const po::positional_options_description* positional, int argc, char** argv,
                        po::variables_map& vm) {
  options.add_options()("help,h", "print this help and exit");
  const std::string command = "brickyard " + std::string(spec.name);
  try {
    po::command_line_parser parser(argc, argv);
    parser.options(options);
    // No abbreviated options: --volum must not silently mean --volume in a script.
    parser.style(po::command_line_style::default_style & ~po::command_line_style::allow_guessing);
    // Without positional arguments of its own a command refuses stray words instead of ignoring them.
    const po::positional_options_description none;
    parser.positional(positional != nullptr ? *positional : none);
    po::store(parser.run(), vm);
    if (vm.count("help") != 0) {
      std::cout << "usage: " << command << " " << spec.synopsis << "\n\n" << spec.summary << "\n\n" << options;
      std::cout.flush();
      return false;
    }
    po::notify(vm);
  } catch (const po::invalid_option_value& e) {
    // Every typed option is a number ("the argument ('abc') for option '--devices' is invalid"): an integer one
    // also refuses fractions and integers beyond 64 bits, which its message says. Its own range is checked later.
    std::string name = e.get_option_name();
    name.erase(0, name.find_first_not_of('-'));
    const po::option_description* option = options.find_nothrow(name, false);
    const bool integer =
        option != nullptr && dynamic_cast<const po::typed_value<std::int64_t>*>(option->semantic().get()) != nullptr;
    throw InputError(command + ": " + e.what() + ": expected " +
                     (integer ? "an integer of at most 64 bits" : "a number") + " (see " + command + " --help)");
  } catch (const po::too_many_positional_options_error& e) {
    throw InputError(command + ": " + e.what() + ": a stray word, or a value after an option that takes none (see " +
                     command + " --help)");
  } catch (const po::error& e) {
    throw InputError(command + ": " + e.what() + " (see " + command + " --help)");
  }
  return true;
}

std::int64_t option_int(const po::variables_map& vm, const std::string& name, std::int64_t lo, std::int64_t hi) {
  const std::int64_t v = vm[name].as<std::int64_t>();
  if (v < lo || v > hi) {
    const std::string expected = hi == INT64_MAX
                                     ? "an integer >= " + std::to_string(lo)
                                     : "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    throw InputError("--" + name + ": expected " + expected + ", got " + std::to_string(v));
  }
  return v;
}

double option_number(const po::variables_map& vm, const std::string& name, double lo, bool lo_open) {
  const double v = vm[name].as<double>();
  if (!std::isfinite(v) || v < lo || (lo_open && v == lo)) {
    std::ostringstream msg;
    msg << "--" << name << ": expected a number " << (lo_open ? "> " : ">= ") << lo << ", got " << v;
    throw InputError(msg.str());
  }
  return v;
}

Extent3 parse_volume(std::string_view text, std::string_view option) {
  std::vector<std::int64_t> dims;
  std::size_t start = 0;
  bool ok = !text.empty();
  while (ok && start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    std::int64_t v = 0;
    const char* first = text.data() + start;
    const char* last = text.data() + comma;
    const auto [ptr, ec] = std::from_chars(first, last, v);
    ok = ec == std::errc() && ptr == last && v >= 1 && v <= (std::int64_t{1} << 30);
    dims.push_back(v);
    start = comma + 1;
  }
  if (!ok || (dims.size() != 1 && dims.size() != 3)) {
    throw InputError(std::string(option) + ": expected X or X,Y,Z with integers in [1, 2^30], got '" +
                     std::string(text) + "'");
  }
  if (dims.size() == 1) return {dims[0], dims[0], dims[0]};
  return {dims[0], dims[1], dims[2]};
}

void check_out_name(const std::string& option, const std::string& path) {
  if (path.empty()) throw InputError(option + ": expected a file name, got an empty one");
  if (path.front() == '-') {
    throw InputError(option + ": expected a file name, got '" + path + "', an option? (write ./" + path +
                     " for a file of that name)");
  }
}

namespace {

namespace fs = std::filesystem;

// The file an output path stands for: the path itself, or what its symbolic links name, followed to the end (a
// dangling link names a file to create), so that writing replaces the file and keeps the links.
fs::path out_target(const std::string& option, const fs::path& path) {
  fs::path p = path;
  std::error_code ec;
  for (int hops = 0; fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    if (hops == 40) throw InputError(option + " " + path.string() + ": expected a file, got a loop of links");
    const fs::path to = fs::read_symlink(p, ec);
    p = to.is_absolute() ? to : p.parent_path() / to;
  }
  return p;
}

// A new, empty file beside `target` that no one else has (O_EXCL), named after it so that one left by a killed run
// says whose it was: ".NAME.brickyard-PID-N". Created with mode 0666, which the umask narrows as for any new file.
// Empty when none can be made.
std::string new_temporary(const fs::path& dir, const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  const std::string base = target.filename().string().substr(0, 100);  // well inside NAME_MAX with the suffix
  for (int attempt = 0; attempt < 100; ++attempt) {
    const std::string name =
        (dir / ("." + base + ".brickyard-" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1))))
            .string();
    const int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      ::close(fd);
      return name;
    }
    if (errno != EEXIST) return {};
  }
  return {};
}

fs::path parent_of(const fs::path& p) { return p.has_parent_path() ? p.parent_path() : fs::path("."); }

}  // namespace

void check_dir_takes_files(const std::string& shown, const std::string& dir) {
  const std::string probe = new_temporary(dir, "probe");
  if (probe.empty()) {
    throw InputError(shown + ": no file can be made in " + dir + " (" + std::strerror(errno) + ")");
  }
  std::error_code ec;
  fs::remove(probe, ec);
}

void check_out_file(const std::string& option, const std::string& path, bool force,
                    const std::vector<std::string>& inputs) {
  check_out_name(option, path);
  std::error_code ec;
  const std::string shown = option + " " + path;
  // What the path is, links followed by the system (which also knows /proc's links, as /dev/stdout's to a pipe).
  const fs::file_status followed = fs::status(path, ec);
  if (fs::exists(followed) && !fs::is_regular_file(followed) && !fs::is_directory(followed)) {
    throw InputError(shown + ": expected a regular file, got a special file (a device, a pipe or a socket)");
  }
  const fs::path target = out_target(option, path);
  if (fs::is_directory(target, ec)) throw InputError(shown + ": expected a file, got a directory");
  if (target.filename().string().size() > 255) {  // NAME_MAX of Linux file systems: known now, not after the work
    throw InputError(shown + ": expected a file name of at most 255 bytes, got one of " +
                     std::to_string(target.filename().string().size()));
  }
  const fs::path dir = parent_of(target);
  if (!fs::is_directory(dir, ec)) {
    throw InputError(shown + ": expected a file in an existing directory, got one in " + dir.string() +
                     ", which is no directory");
  }
  if (fs::exists(target, ec)) {
    for (const std::string& in : inputs) {
      if (fs::equivalent(target, in, ec)) {
        throw InputError(shown + ": expected a file other than the input " + in + ", got that file");
      }
    }
    if (!force) throw InputError(shown + ": the file exists (pass --force to overwrite it)");
  }
  // The file is written beside its target and renamed over it: that needs a new file in the directory.
  check_dir_takes_files(shown, dir.string());
}

void write_out_file(const std::string& option, const std::string& path, bool replace,
                    const std::function<void(const std::string&)>& write) {
  const fs::path target = out_target(option, path);
  const std::string shown = option + " " + path;
  const std::string partial = new_temporary(parent_of(target), target);
  if (partial.empty()) {
    throw InputError(shown + ": no file can be made in " + parent_of(target).string() + " (" + std::strerror(errno) +
                     ")");
  }
  std::error_code ignored;
  try {
    write(partial);
  } catch (const std::exception& e) {
    fs::remove(partial, ignored);
    throw InputError(shown + ": cannot write the file (" + e.what() + "); nothing was changed");
  }
  // A file that is replaced keeps its mode and, where this process may set it, its owner.
  struct stat st {};
  if (replace && ::stat(target.c_str(), &st) == 0) {
    ::chmod(partial.c_str(), st.st_mode & 07777);
    if (::chown(partial.c_str(), st.st_uid, st.st_gid) != 0) {
      // Not ours to give away: the file then belongs to whoever wrote it, as any rewritten file would.
    }
  }
  if (replace) {
    std::error_code ec;
    fs::rename(partial, target, ec);
    if (ec) {
      fs::remove(partial, ignored);
      throw InputError(shown + ": cannot replace the file (" + ec.message() + "); nothing was changed");
    }
    return;
  }
  // Without --force a file that appeared since the check (another run) is not replaced: the new one is kept aside.
  if (::renameat2(AT_FDCWD, partial.c_str(), AT_FDCWD, target.c_str(), RENAME_NOREPLACE) == 0) return;
  if (errno == EINVAL || errno == ENOSYS) {  // a file system without it: a hard link does the same, where it can
    if (::link(partial.c_str(), target.c_str()) == 0) {
      fs::remove(partial, ignored);
      return;
    }
  }
  if (errno == EEXIST) {
    throw InputError(shown + ": the file appeared while this ran (another run?); this result is in " + partial +
                     " (pass --force to overwrite)");
  }
  const std::string why = std::strerror(errno);
  fs::remove(partial, ignored);
  throw InputError(shown + ": cannot create the file (" + why + ")");
}

void write_json_out_file(const std::string& option, const std::string& path, bool replace, const Json& document) {
  write_out_file(option, path, replace, [&](const std::string& file) {
    std::ofstream f(file);
    f << document.dump(2) << "\n";
    if (!f.flush()) throw std::runtime_error("write failed");
  });
}

void print_error_line(std::string message) {
  for (char& c : message) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  // One write with its newline: the lines of ranks that fail together (under mpirun) stay whole.
  std::cerr << (message + '\n') << std::flush;
}

int report_error(std::string_view command, const std::exception& e) {
  const bool input = dynamic_cast<const InputError*>(&e) != nullptr ||
                     dynamic_cast<const std::invalid_argument*>(&e) != nullptr ||
                     dynamic_cast<const TraceError*>(&e) != nullptr;
  print_error_line(input ? std::string(e.what())
                         : "brickyard " + std::string(command) + ": internal error: " + e.what());
  return input ? 2 : 1;
}

void print_json(const Json& document) {
  const std::string text = document.dump(-1, ' ', false, Json::error_handler_t::replace);
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}

void TextTable::print(std::ostream& out) const {
  std::vector<std::size_t> width(headers_.size());
  for (std::size_t c = 0; c < headers_.size(); ++c) width[c] = headers_[c].size();
  for (const auto& row : rows_) {
    for (std::size_t c = 0; c < row.size() && c < width.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string text;
    for (std::size_t c = 0; c < width.size(); ++c) {
      const std::string cell = c < cells.size() ? cells[c] : "";
      const std::string pad(width[c] - cell.size(), ' ');
      if (c > 0) text += "  ";
      text += c == 0 ? cell + pad : pad + cell;
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    out << text << '\n';
  };
  line(headers_);
  for (const auto& row : rows_) line(row);
}

std::string fixed(double value, int decimals) {
  if (std::isnan(value)) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

}  // namespace brickyard
