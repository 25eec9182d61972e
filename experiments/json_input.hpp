#pragma once
// Strict reading of JSON input (experiment files, JOBS.json, --set values): every value is checked for type and
// range where it is read, unknown keys are refused, and every error is one line naming the input and the JSON
// pointer: "FILE: /json/pointer: expected …, got …" (experiments/commands.hpp's InputError).
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace brickyard {

// Objects keep the order they were written in, so sweeps cross in file order and results list keys as written.
using Json = nlohmann::ordered_json;

// Where a value came from: a source ("experiments/table1.json", "JOBS.json", "--set cluster.devices") and a JSON
// pointer inside it ("/cluster/devices", empty for the whole document).
class JsonWhere {
 public:
  explicit JsonWhere(std::string source, std::string pointer = {})
      : source_(std::move(source)), pointer_(std::move(pointer)) {}

  // The location of a member or an element (the key escaped as RFC 6901 asks: ~ → ~0, / → ~1).
  [[nodiscard]] JsonWhere operator/(std::string_view key) const;
  [[nodiscard]] JsonWhere operator/(std::size_t index) const;

  [[nodiscard]] const std::string& source() const { return source_; }
  [[nodiscard]] const std::string& pointer() const { return pointer_; }
  // "SOURCE: /pointer" (or "SOURCE" for the whole document).
  [[nodiscard]] std::string str() const;

  // Throws InputError "SOURCE: /pointer: expected EXPECTED, got <the value, abbreviated>".
  [[noreturn]] void fail(std::string_view expected, const Json& got) const;
  // Throws InputError "SOURCE: /pointer: expected EXPECTED, got GOT" with GOT as written.
  [[noreturn]] void fail_text(std::string_view expected, std::string_view got) const;

 private:
  std::string source_;
  std::string pointer_;
};

// A value as an error line shows it: its compact JSON, abbreviated past 60 characters.
std::string describe(const Json& value);

// Deepest nesting of objects and arrays a JSON input may have (the schema needs 4).
inline constexpr std::size_t kMaxJsonDepth = 64;

// Parses JSON text strictly: a syntax error, a number beyond double range, a key written twice in one object or
// nesting deeper than kMaxJsonDepth is an InputError naming `display_name` (and the JSON pointer where known).
Json parse_json_text(const std::string& text, const std::string& display_name);

// Reads and parses a JSON file as parse_json_text does; an unreadable file or a directory is an InputError too.
Json read_json_file(const std::string& path, const std::string& display_name);

// Typed readers: each checks type and range and fails at `where` otherwise. Numbers written with a fraction that is
// zero (8.0, 1e3) count as integers.
std::int64_t read_int(const Json& value, const JsonWhere& where, std::int64_t lo = std::numeric_limits<int>::min(),
                      std::int64_t hi = std::numeric_limits<int>::max());
std::uint64_t read_seed(const Json& value, const JsonWhere& where);
// lo_open: the bound lo itself is excluded (expected a number > lo).
double read_number(const Json& value, const JsonWhere& where, double lo = -std::numeric_limits<double>::max(),
                   bool lo_open = false, double hi = std::numeric_limits<double>::max());
bool read_bool(const Json& value, const JsonWhere& where);
std::string read_string(const Json& value, const JsonWhere& where);
// A path as written, relative to `base_dir` (the experiment file's folder; empty: the working directory, as for a
// --set); an absolute path as it is.
std::string read_path(const Json& value, const JsonWhere& where, const std::string& base_dir);
// One of `names`; the error lists them.
std::string read_choice(const Json& value, const JsonWhere& where, std::initializer_list<std::string_view> names);
const Json& read_object(const Json& value, const JsonWhere& where);
const Json& read_array(const Json& value, const JsonWhere& where, std::size_t min_size = 0);

// Fails at the first key of `object` that is not in `allowed`, listing the allowed keys (and the closest one).
void check_keys(const Json& object, const JsonWhere& where, std::initializer_list<std::string_view> allowed);
// The same message for one unknown key, for callers that check keys themselves.
[[noreturn]] void fail_unknown_key(const JsonWhere& key_where, std::string_view key,
                                   std::initializer_list<std::string_view> allowed);
[[noreturn]] void fail_unknown_key(const JsonWhere& key_where, std::string_view key,
                                   const std::vector<std::string>& allowed);

// The allowed key closest to `key` by edit distance, or empty when none is close.
std::string closest_name(std::string_view key, const std::vector<std::string>& names);

}  // namespace brickyard
