#include "experiments/cli.hpp"

#include <unistd.h>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <system_error>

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
    // Every typed option is a number ("the argument ('abc') for option '--devices' is invalid").
    throw InputError(command + ": " + e.what() + ": expected a number (see " + command + " --help)");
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

void check_out_file(const std::string& option, const std::string& path, bool force,
                    const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  check_out_name(option, path);
  std::error_code ec;
  const fs::path p(path);
  if (fs::is_directory(p, ec)) throw InputError(option + " " + path + ": expected a file, got a directory");
  const fs::path parent = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) {
    throw InputError(option + " " + path + ": expected a file in an existing directory, got one in " + parent.string() +
                     ", which is no directory");
  }
  const bool exists = fs::exists(p, ec);
  if (exists) {
    for (const std::string& in : inputs) {
      if (fs::equivalent(p, in, ec)) {
        throw InputError(option + " " + path + ": expected a file other than the input " + in + ", got that file");
      }
    }
    if (!force) throw InputError(option + " " + path + ": the file exists (pass --force to overwrite it)");
    // Opening to append changes nothing in the file.
    if (!std::ofstream(p, std::ios::app)) throw InputError(option + " " + path + ": the file cannot be written");
    return;
  }
  const bool made = static_cast<bool>(std::ofstream(p));
  fs::remove(p, ec);
  if (!made) throw InputError(option + " " + path + ": no file can be made there");
}

void write_out_file(const std::string& option, const std::string& path,
                    const std::function<void(const std::string&)>& write) {
  namespace fs = std::filesystem;
  const std::string partial = path + ".partial-" + std::to_string(::getpid());
  std::error_code ec;
  try {
    write(partial);
  } catch (const std::exception& e) {
    fs::remove(partial, ec);
    throw InputError(option + " " + path + ": cannot write the file (" + e.what() + "); nothing was changed");
  }
  fs::rename(partial, path, ec);
  if (ec) {
    fs::remove(partial, ec);
    throw InputError(option + " " + path + ": cannot replace the file (" + ec.message() + "); nothing was changed");
  }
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

std::string number_text(double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return ec == std::errc() ? std::string(buffer, end) : std::to_string(value);
}

std::string fixed(double value, int decimals) {
  if (std::isnan(value)) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

}  // namespace brickyard
