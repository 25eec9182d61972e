#include "experiments/json_input.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/number_text.hpp"
#include "experiments/commands.hpp"

namespace brickyard {

namespace {

std::string escape_pointer_token(std::string_view key) {
  std::string out;
  out.reserve(key.size());
  for (const char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += ", ";
    out += names[i];
  }
  return out;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// An integral double within int64 (1e3, 8.0), as JSON writers and people write integers.
bool integral_value(const Json& v, std::int64_t& out) {
  if (v.is_number_integer()) {
    if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) return false;
    out = v.get<std::int64_t>();
    return true;
  }
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!std::isfinite(d) || d != std::floor(d) || std::fabs(d) > 9.0e15) return false;
    out = static_cast<std::int64_t>(d);
    return true;
  }
  return false;
}

}  // namespace

JsonWhere JsonWhere::operator/(std::string_view key) const {
  return JsonWhere(source_, pointer_ + "/" + escape_pointer_token(key));
}

JsonWhere JsonWhere::operator/(std::size_t index) const {
  return JsonWhere(source_, pointer_ + "/" + std::to_string(index));
}

std::string JsonWhere::str() const { return pointer_.empty() ? source_ : source_ + ": " + pointer_; }

void JsonWhere::fail(std::string_view expected, const Json& got) const { fail_text(expected, describe(got)); }

void JsonWhere::fail_text(std::string_view expected, std::string_view got) const {
  throw InputError(str() + ": expected " + std::string(expected) + ", got " + std::string(got));
}

std::string describe(const Json& value) {
  std::string text = value.dump(-1, ' ', false, Json::error_handler_t::replace);
  constexpr std::size_t limit = 60;
  if (text.size() > limit) text = text.substr(0, limit - 3) + "...";
  return text;
}

Json parse_json_text(const std::string& text, const std::string& display_name) {
  // The parser's callback sees every key in order: one frame per open object or array keeps the keys seen so far
  // (nlohmann would keep the last of two equal keys without a word) and the JSON pointer for the error.
  struct Frame {
    bool array{false};
    std::size_t index{0};
    std::string key;
    std::vector<std::string> keys;
  };
  std::vector<Frame> frames;
  const auto where = [&] {
    JsonWhere at(display_name);
    for (const Frame& f : frames) at = f.array ? at / f.index : at / f.key;
    return at;
  };
  const auto element_done = [&] {
    if (!frames.empty() && frames.back().array) ++frames.back().index;
  };
  using Event = nlohmann::detail::parse_event_t;
  const Json::parser_callback_t callback = [&](int, Event event, Json& parsed) {
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        // dump() and the destructor recurse: a document nested this deep would overflow the stack.
        if (frames.size() >= kMaxJsonDepth) {
          where().fail_text("JSON nested at most " + std::to_string(kMaxJsonDepth) + " deep", "deeper nesting");
        }
        frames.push_back({event == Event::array_start, 0, {}, {}});
        break;
      case Event::key: {
        Frame& f = frames.back();
        f.key = parsed.get<std::string>();
        if (std::find(f.keys.begin(), f.keys.end(), f.key) != f.keys.end()) {
          where().fail_text("every key once", "\"" + f.key + "\" twice");
        }
        f.keys.push_back(f.key);
        break;
      }
      case Event::object_end:
      case Event::array_end:
        frames.pop_back();
        element_done();
        break;
      case Event::value:
        element_done();
        break;
    }
    return true;
  };
  // nlohmann's lexer takes a NUL byte for the end of the input and would ignore whatever follows it.
  if (const auto nul = text.find('\0'); nul != std::string::npos) {
    throw InputError(display_name + ": expected valid JSON, got a NUL byte at byte " + std::to_string(nul + 1));
  }
  try {
    return Json::parse(text, callback);
  } catch (const Json::exception& e) {
    // nlohmann's text starts with "[json.exception.parse_error.101] "; the rest says where and what.
    std::string what = e.what();
    if (const auto close = what.find("] "); close != std::string::npos) what = what.substr(close + 2);
    if (dynamic_cast<const Json::parse_error*>(&e) != nullptr) what = "a " + what;
    throw InputError(display_name + ": expected valid JSON, got " + what);
  }
}

Json read_json_file(const std::string& path, const std::string& display_name) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(display_name + ": expected a JSON file, got a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(display_name + ": cannot open the file (expected a readable JSON file)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_json_text(buffer.str(), display_name);
}

std::int64_t read_int(const Json& value, const JsonWhere& where, std::int64_t lo, std::int64_t hi) {
  std::int64_t v = 0;
  auto expected = [&] {
    if (lo == std::numeric_limits<int>::min() && hi == std::numeric_limits<int>::max())
      return std::string("an integer");
    if (hi == std::numeric_limits<int>::max() || hi == std::numeric_limits<std::int64_t>::max()) {
      return "an integer >= " + std::to_string(lo);
    }
    return "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  };
  if (!integral_value(value, v) || v < lo || v > hi) where.fail(expected(), value);
  return v;
}

std::uint64_t read_seed(const Json& value, const JsonWhere& where) {
  // The range of the command line's --seed and of a trace header's camera.seed, so that every seed a file names can
  // also be given on the command line and stored in a trace.
  std::int64_t v = 0;
  if (!integral_value(value, v) || v < 0) {
    where.fail("an integer in [0, " + std::to_string(std::numeric_limits<std::int64_t>::max()) + "]", value);
  }
  return static_cast<std::uint64_t>(v);
}

double read_number(const Json& value, const JsonWhere& where, double lo, bool lo_open, double hi) {
  auto expected = [&] {
    std::string text = "a number";
    const bool has_lo = lo > -std::numeric_limits<double>::max();
    const bool has_hi = hi < std::numeric_limits<double>::max();
    if (has_lo && has_hi) {
      text += std::string(" in ") + (lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + "]";
    } else if (has_lo) {
      text += (lo_open ? " > " : " >= ") + number_text(lo);
    } else if (has_hi) {
      text += " <= " + number_text(hi);
    }
    return text;
  };
  if (!value.is_number()) where.fail(expected(), value);
  const double v = value.get<double>();
  if (!std::isfinite(v) || v < lo || (lo_open && v == lo) || v > hi) where.fail(expected(), value);
  return v;
}

bool read_bool(const Json& value, const JsonWhere& where) {
  if (!value.is_boolean()) where.fail("true or false", value);
  return value.get<bool>();
}

std::string read_string(const Json& value, const JsonWhere& where) {
  if (!value.is_string()) where.fail("a string", value);
  return value.get<std::string>();
}

std::string read_path(const Json& value, const JsonWhere& where, const std::string& base_dir) {
  const std::filesystem::path p = read_string(value, where);
  return p.empty() || p.is_absolute() || base_dir.empty()
             ? p.string()
             : (std::filesystem::path(base_dir) / p).lexically_normal().string();
}

std::string read_choice(const Json& value, const JsonWhere& where, std::initializer_list<std::string_view> names) {
  std::vector<std::string> list(names.begin(), names.end());
  const std::string expected = "one of " + join(list);
  if (!value.is_string()) where.fail(expected, value);
  const std::string v = value.get<std::string>();
  if (std::find(list.begin(), list.end(), v) == list.end()) where.fail(expected, value);
  return v;
}

const Json& read_object(const Json& value, const JsonWhere& where) {
  if (!value.is_object()) where.fail("an object", value);
  return value;
}

const Json& read_array(const Json& value, const JsonWhere& where, std::size_t min_size) {
  if (!value.is_array()) where.fail(min_size > 0 ? "a non-empty list" : "a list", value);
  if (value.size() < min_size) {
    where.fail(
        min_size == 1 ? std::string("a non-empty list") : "a list of at least " + std::to_string(min_size) + " values",
        value);
  }
  return value;
}

std::string closest_name(std::string_view key, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, key.size() / 3) + 1;
  for (const auto& n : names) {
    // A key that is the start of a name (ns_per_pixel → ns_per_pixel_layer) is as good as one typo.
    const bool prefix = key.size() >= 3 && n.starts_with(key);
    const std::size_t d = prefix ? 1 : edit_distance(key, n);
    if (d < best_distance) {
      best_distance = d;
      best = n;
    }
  }
  return best;
}

void fail_unknown_key(const JsonWhere& key_where, std::string_view key, const std::vector<std::string>& allowed) {
  std::string expected = allowed.empty() ? "no keys here" : "one of " + join(allowed);
  if (const std::string near = closest_name(key, allowed); !near.empty()) expected += " (did you mean " + near + "?)";
  key_where.fail_text(expected, "the unknown key \"" + std::string(key) + "\"");
}

void fail_unknown_key(const JsonWhere& key_where, std::string_view key,
                      std::initializer_list<std::string_view> allowed) {
  fail_unknown_key(key_where, key, std::vector<std::string>(allowed.begin(), allowed.end()));
}

void check_keys(const Json& object, const JsonWhere& where, std::initializer_list<std::string_view> allowed) {
  for (const auto& [key, value] : object.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) fail_unknown_key(where / key, key, allowed);
  }
}

}  // namespace brickyard
