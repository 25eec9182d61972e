#pragma once
// Shared pieces of the subcommands: option parsing with Boost.Program_options that turns every parse error into one
// InputError line, option value checks, the volume syntax X[,Y,Z], JSON on stdout and text tables on stderr.
#include <boost/program_options.hpp>
#include <cstdint>
#include <exception>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "core/brick_grid.hpp"
#include "core/number_text.hpp"  // number_text: defaults in --help and numbers in messages
#include "experiments/json_input.hpp"

namespace brickyard {

namespace po = boost::program_options;

// What a subcommand tells the parser: its name, a one-line synopsis and its options.
struct CommandSpec {
  std::string_view name;      // "distribute"
  std::string_view synopsis;  // "--volume X[,Y,Z] --brick-size S ... [--json]"
  std::string_view summary;   // one sentence: what it does
};

// Parses argv (argv[0] is the subcommand) into `vm`. Adds --help; when it is given, prints the usage on stdout and
// returns false. Unknown options, bad values and missing required options throw InputError naming the command.
bool parse_command_line(const CommandSpec& spec, po::options_description& options,
                        const po::positional_options_description* positional, int argc, char** argv,
                        po::variables_map& vm);

// Range checks on parsed options: InputError "--NAME: expected …, got …".
std::int64_t option_int(const po::variables_map& vm, const std::string& name, std::int64_t lo, std::int64_t hi);
double option_number(const po::variables_map& vm, const std::string& name, double lo, bool lo_open);

// "1024" (a cube) or "1024,512,256"; InputError naming `option` otherwise.
Extent3 parse_volume(std::string_view text, std::string_view option);

// The file an output option (`option`, e.g. "--out") names, checked before any work is done: InputError for an
// empty name, one that starts with '-' (most likely the next option taken as the value), a directory, a folder that
// does not exist, a file that is one of `inputs` (even with `force`), a special file (a device, a pipe), an existing
// file without `force`, and a directory where no file can be made. Symbolic links are followed: the file they name
// is the one written, and the links stay. Leaves the file system as it found it.
void check_out_file(const std::string& option, const std::string& path, bool force,
                    const std::vector<std::string>& inputs = {});
// Writes `path` by calling `write` with the name of a new file beside it (".NAME.brickyard-PID-N"), which then
// becomes `path`: renamed over it when `replace` (keeping the mode, and where allowed the owner, of the file it
// replaces), else only if no file has appeared there since check_out_file (another run): then the new file is kept
// aside and named in the error. A failure (InputError naming the option and the file) leaves an earlier file whole
// and no partial file behind.
void write_out_file(const std::string& option, const std::string& path, bool replace,
                    const std::function<void(const std::string&)>& write);
// write_out_file of `document` as indented JSON with a final newline.
void write_json_out_file(const std::string& option, const std::string& path, bool replace, const Json& document);
// InputError("SHOWN: no file can be made in DIR (why)") unless a new file can be made in `dir`.
void check_dir_takes_files(const std::string& shown, const std::string& dir);
// The start of every check of an output path: InputError for an empty one or one that starts with '-'.
void check_out_name(const std::string& option, const std::string& path);

// One line on stderr, whatever the message holds (line breaks become spaces).
void print_error_line(std::string message);
// Prints the line for an exception that escaped `brickyard COMMAND` and returns the exit code: bad input
// (InputError, std::invalid_argument, TraceError) is its own message and 2, anything else "brickyard COMMAND:
// internal error: …" and 1.
int report_error(std::string_view command, const std::exception& e);

// One JSON document on stdout, compact, newline-terminated, flushed.
void print_json(const Json& document);

// A plain text table (first column left-aligned, the rest right-aligned) for stderr.
class TextTable {
 public:
  explicit TextTable(std::vector<std::string> headers) : headers_(std::move(headers)) {}
  void add_row(std::vector<std::string> cells) { rows_.push_back(std::move(cells)); }
  void print(std::ostream& out) const;

 private:
  std::vector<std::string> headers_;
  std::vector<std::vector<std::string>> rows_;
};

// A number with a fixed count of decimals ("12.35"); "-" for NaN.
std::string fixed(double value, int decimals);

}  // namespace brickyard
