#include "experiments/resume_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <span>
#include <sstream>
#include <utility>

#include "core/trace.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "experiments/point_record.hpp"
#include "experiments/version.hpp"

namespace brickyard {

namespace {

namespace fs = std::filesystem;

constexpr char kMagic[4] = {'B', 'Y', 'R', 'L'};
constexpr std::size_t kRecordHead = 12;  // magic, payload bytes, CRC-32
constexpr const char* kFormat = "brickyard resume log";
constexpr int kVersion = 1;

void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out += static_cast<char>((v >> (8 * i)) & 0xffU);
}

std::uint32_t get_u32(const std::string& in, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(in[at + static_cast<std::size_t>(i)]);
  return v;
}

std::uint32_t crc_of(const std::string& bytes, std::size_t at, std::size_t n) {
  return crc32(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()) + at, n));
}

// The first place where two values differ, as a JSON pointer; an array that differs anywhere is named as a whole
// (a list is one key of the schema).
std::optional<std::string> first_difference(const Json& a, const Json& b, const std::string& at) {
  if (a.is_object() && b.is_object()) {
    for (const auto& [key, value] : a.items()) {
      if (!b.contains(key)) return at + "/" + key;
      if (auto d = first_difference(value, b[key], at + "/" + key)) return d;
    }
    for (const auto& [key, value] : b.items()) {
      if (!a.contains(key)) return at + "/" + key;
    }
    return std::nullopt;
  }
  if (a != b) return at;
  return std::nullopt;
}

std::string shown(const Json& doc, const std::string& pointer) {
  const Json::json_pointer p(pointer);
  if (!doc.contains(p)) return "none";
  std::string text = doc.at(p).dump();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

std::string dotted(const std::string& pointer) {  // "/cluster/devices" → "cluster.devices"
  std::string key = pointer.substr(1);
  std::replace(key.begin(), key.end(), '/', '.');
  return key;
}

std::string header_bytes(const Json& identity) {
  return log_record_bytes(Json{{"format", kFormat}, {"version", kVersion}, {"identity", identity}});
}

bool is_header(const Json& record) {
  return record.is_object() && record.value("format", "") == kFormat && record.value("version", 0) == kVersion &&
         record.contains("identity");
}

// A replayed trace's contents: its size and the CRC-32 of all its bytes (a file rewritten under the same name changes
// the results as much as a key does).
Json file_identity(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> buffer(1 << 20);
  std::uint32_t crc = 0;
  std::uint64_t bytes = 0;
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const auto n = static_cast<std::size_t>(in.gcount());
    crc = crc32(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(buffer.data()), n), crc);
    bytes += n;
  }
  return {{"bytes", bytes}, {"crc32", crc}};
}

}  // namespace

Json run_identity(const Experiment& experiment, const std::vector<Point>& points) {
  Json list = Json::array();
  std::map<std::string, Json> files;
  for (const Point& p : points) {
    Json point{{"params", p.params}, {"config", config_to_json(p.config)}};
    if (p.config.costs.source == CostSourceKind::trace) {
      const std::string& path = p.config.costs.trace_path;
      if (!files.contains(path)) files[path] = file_identity(path);
      point["trace_file"] = files[path];
    }
    list.push_back(std::move(point));
  }
  return {{"brickyard_version", std::string(version())},
          {"name", experiment.name},
          {"compare", experiment.compare},
          {"points", std::move(list)}};
}

void check_same_identity(const std::string& option, const Json& logged, const Json& now) {
  const std::string expected = option + ": expected the experiment that the log was written for, got a different ";
  const std::string advice = "; run it into a new --out, or pass --out DIR --force to start over";
  for (const char* key : {"brickyard_version", "name", "compare"}) {
    if (logged.value(key, Json()) != now.value(key, Json())) {
      throw InputError(expected + key + " (" + shown(logged, std::string("/") + key) + " in the log, " +
                       shown(now, std::string("/") + key) + " now)" + advice);
    }
  }
  const Json& a = logged.at("points");
  const Json& b = now.at("points");
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    const auto name = [&](const std::string& key, const std::string& where) {
      throw InputError(expected + key + " (point " + std::to_string(i) + ": " + shown(a[i], where) + " in the log, " +
                       shown(b[i], where) + " now)" + advice);
    };
    if (const auto d = first_difference(a[i].at("params"), b[i].at("params"), "")) {
      name(d->substr(1, d->find('/', 1) == std::string::npos ? std::string::npos : d->find('/', 1) - 1),
           "/params" + *d);
    }
    if (const auto d = first_difference(a[i].at("config"), b[i].at("config"), "")) name(dotted(*d), "/config" + *d);
    if (a[i].value("trace_file", Json()) != b[i].value("trace_file", Json())) {
      name("costs.trace file (its bytes, or their CRC-32)", "/trace_file");
    }
  }
  if (a.size() != b.size()) {
    throw InputError(expected + "sweep (" + std::to_string(a.size()) + " points in the log, " +
                     std::to_string(b.size()) + " now)" + advice);
  }
}

std::string resume_log_path(const std::string& dir, int rank) {
  return (fs::path(dir) / (rank == 0 ? std::string("points.log") : "points.rank-" + std::to_string(rank) + ".log"))
      .string();
}

std::vector<std::string> resume_log_paths(const std::string& dir) {
  std::vector<std::string> paths;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return paths;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const bool rank_log = name.starts_with("points.rank-") && name.ends_with(".log");
    if (name == "points.log" || rank_log) paths.push_back(entry.path().string());
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

std::string resume_dir(const std::string& resume, const std::string& out, bool force) {
  if (force) {
    throw InputError("--resume " + resume +
                     ": expected no --force (a resume keeps the points already run; --out DIR --force starts over)");
  }
  std::error_code ec;
  if (!out.empty() && fs::weakly_canonical(out, ec) != fs::weakly_canonical(resume, ec)) {
    throw InputError("--resume " + resume + ": expected no --out, or the same directory, got --out " + out);
  }
  check_out_name("--resume", resume);
  return resume;
}

void remove_resume_logs(const std::string& dir) {
  std::error_code ec;
  for (const std::string& path : resume_log_paths(dir)) fs::remove(path, ec);
}

std::string log_record_bytes(const Json& payload) {
  const std::vector<std::uint8_t> cbor = Json::to_cbor(payload);
  std::string out(kMagic, sizeof kMagic);
  put_u32(out, static_cast<std::uint32_t>(cbor.size()));
  put_u32(out, crc32(cbor));
  out.append(reinterpret_cast<const char*>(cbor.data()), cbor.size());
  return out;
}

LogRecords read_log_records(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw InputError(path + ": cannot read the resume log (" + std::strerror(errno) + ")");
  const std::string bytes = text.str();
  LogRecords out;
  out.file_bytes = bytes.size();
  std::size_t at = 0;
  while (at + kRecordHead <= bytes.size() && std::memcmp(bytes.data() + at, kMagic, sizeof kMagic) == 0) {
    const std::size_t n = get_u32(bytes, at + 4);
    if (n > bytes.size() - at - kRecordHead || crc_of(bytes, at + kRecordHead, n) != get_u32(bytes, at + 8)) break;
    Json record = Json::from_cbor(bytes.begin() + static_cast<std::ptrdiff_t>(at + kRecordHead),
                                  bytes.begin() + static_cast<std::ptrdiff_t>(at + kRecordHead + n), true, false);
    if (record.is_discarded()) break;
    out.records.push_back(std::move(record));
    at += kRecordHead + n;
  }
  out.trusted_bytes = at;
  return out;
}

std::vector<PointResult> read_resume_logs(const std::string& option, const std::string& dir, const Json& identity,
                                          std::size_t point_count) {
  const std::vector<std::string> paths = resume_log_paths(dir);
  // A run killed before it began its log left no point: all run. Results without a log are no run to finish.
  for (const char* name : {"summary.json", "frames.csv", "config.json"}) {
    if (paths.empty() && fs::exists(fs::path(dir) / name)) {
      throw InputError(option + ": expected the --out directory of a run with its points.log, got one with " + name +
                       " but no log (pass --out DIR --force to run it again)");
    }
  }
  std::vector<PointResult> results(point_count);
  for (const std::string& path : paths) {
    const LogRecords log = read_log_records(path);
    if (log.records.empty()) continue;  // the header itself was torn: nothing was finished
    if (!is_header(log.records.front())) {
      throw InputError(option + ": " + path + ": expected a brickyard resume log, got a file of another kind");
    }
    check_same_identity(option, log.records.front().at("identity"), identity);
    for (std::size_t r = 1; r < log.records.size(); ++r) {
      PointResult p;
      std::size_t i = 0;
      try {
        i = point_record_from(log.records[r], p);
      } catch (const std::exception& e) {
        throw InputError(option + ": " + path + ": expected a finished point in record " + std::to_string(r) +
                         ", got one this brickyard cannot read (" + e.what() + ")");
      }
      if (i >= point_count) {
        throw InputError(option + ": " + path + ": expected a point index below " + std::to_string(point_count) +
                         ", got " + std::to_string(i));
      }
      if (!results[i].finished) results[i] = std::move(p);
    }
  }
  return results;
}

ResumeLogWriter::ResumeLogWriter(std::string option, std::string path, Json identity)
    : option_(std::move(option)), path_(std::move(path)), identity_(std::move(identity)) {}

ResumeLogWriter::~ResumeLogWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void ResumeLogWriter::fail(const std::string& what, int error) const {
  throw InputError(option_ + ": " + what + " " + path_ + " (" + std::strerror(error) +
                   "); the points it holds are kept: finish the run with --resume " +
                   fs::path(path_).parent_path().string());
}

void ResumeLogWriter::open() {
  const fs::path dir = fs::path(path_).parent_path();
  std::error_code ec;
  for (fs::path d = fs::absolute(dir, ec).lexically_normal(); !d.empty() && !fs::exists(d, ec); d = d.parent_path()) {
    if (d.has_filename()) dirs_.push_back(d.string());
    if (d == d.parent_path()) break;
  }
  fs::create_directories(dir, ec);
  if (ec) fail("cannot make the directory of", ec.value());
  const bool existed = fs::exists(path_, ec);
  made_ = !existed;
  std::uint64_t keep = 0;
  if (existed) {
    const LogRecords log = read_log_records(path_);
    if (!log.records.empty() && is_header(log.records.front())) keep = log.trusted_bytes;
  }
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) fail("cannot write the resume log", errno);
  // A torn tail (a record cut by a kill or a full disk) goes; a log without a trusted header starts again.
  if (::ftruncate(fd_, static_cast<off_t>(keep)) != 0) fail("cannot cut the torn end of", errno);
  size_ = static_cast<off_t>(keep);
  if (::lseek(fd_, size_, SEEK_SET) < 0) fail("cannot write the resume log", errno);
  if (keep == 0) write_record(header_bytes(identity_));
  if (!existed) {  // the new name itself must survive a crash
    const int d = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (d >= 0) {
      ::fsync(d);
      ::close(d);
    }
  }
}

void ResumeLogWriter::append(std::size_t index, const PointResult& result) {
  write_record(log_record_bytes(point_record_json(index, result)));
  ++appended_;
}

void ResumeLogWriter::abandon() {
  if (!made_ || appended_ != 0) return;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  std::error_code ec;
  fs::remove(path_, ec);
  for (const std::string& d : dirs_) fs::remove(d, ec);  // only while empty: another rank's log keeps it
  made_ = false;
}

void ResumeLogWriter::write_record(const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : ENOSPC;
      // No torn record stays behind where it can be helped (a later resume would drop it anyway).
      if (::ftruncate(fd_, size_) == 0) ::lseek(fd_, size_, SEEK_SET);
      fail("cannot append to", error);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd_) != 0) {
    const int error = errno;
    if (::ftruncate(fd_, size_) == 0) ::lseek(fd_, size_, SEEK_SET);
    fail("cannot append to", error);
  }
  size_ += static_cast<off_t>(bytes.size());
}

}  // namespace brickyard
