#pragma once
// The resume log of `brickyard run --out DIR`: every process of a run appends each point it finishes to its own log in
// DIR (points.log; under MPI, rank R ≥ 1 writes points.rank-R.log), one record written whole and fsynced as the point
// completes, so that `brickyard run FILE --resume DIR` after a kill, a crash or a full disk runs only the points no
// log holds and writes the same result files as an uninterrupted run.
//
// A log is a sequence of records: "BYRL", u32 payload bytes, u32 CRC-32 of the payload (little endian), the payload
// (CBOR). The first record is the header {"format": "brickyard resume log", "version": 1, "identity": …}, every
// later one a finished point (experiments/point_record.hpp). A record is trusted only when it is complete and its
// checksum matches: reading stops at the first that is not (a torn last record), and a resumed run's appends start
// there, so a torn record is dropped and its point computed again.
#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "experiments/config.hpp"
#include "experiments/json_input.hpp"
#include "experiments/runner.hpp"

namespace brickyard {

// What a run's results depend on: the brickyard version, the experiment's name and comparison, and every point's
// params and resolved configuration (config_to_json: every key of the schema, defaults included). A resume must find
// the same identity in the log.
Json run_identity(const Experiment& experiment, const std::vector<Point>& points);

// InputError("OPTION: expected …, got a different KEY (point i: A in the log, B now) …") naming the first key in
// which `now` differs from `logged`: "brickyard_version", "name", "compare", a swept key or a configuration key
// ("cluster.devices"), or "sweep" for a different number of points.
void check_same_identity(const std::string& option, const Json& logged, const Json& now);

// DIR/points.log for one process or MPI rank 0, DIR/points.rank-R.log for rank R.
std::string resume_log_path(const std::string& dir, int rank);
// The logs in DIR (points.log and points.rank-*.log), sorted; none when DIR does not exist.
std::vector<std::string> resume_log_paths(const std::string& dir);

// The directory `--resume DIR` writes to: DIR. InputError for --force beside it (a resume keeps the earlier points)
// or an --out that names another directory.
std::string resume_dir(const std::string& resume, const std::string& out, bool force);
// Removes the logs in DIR (a run with --force starts over).
void remove_resume_logs(const std::string& dir);

// A log's trusted records (payloads parsed) and how many bytes they take.
struct LogRecords {
  std::vector<Json> records;
  std::uint64_t trusted_bytes{0};
  std::uint64_t file_bytes{0};
};
// InputError naming the file when it cannot be read.
LogRecords read_log_records(const std::string& path);
// One record's bytes (for tests: a log written by hand).
std::string log_record_bytes(const Json& payload);

// The points the logs in DIR hold, finished; the others unfinished (all of them where DIR or its log was never made:
// a run killed before it began). `option` names DIR in errors ("--resume DIR"): InputError for result files without a
// log, or a log whose identity is not `identity` (check_same_identity). A log whose header is torn holds no point.
std::vector<PointResult> read_resume_logs(const std::string& option, const std::string& dir, const Json& identity,
                                          std::size_t point_count);

// Appends finished points to one log. open() opens (or makes, with its directory) the file before any point runs: a
// new or untrusted log starts with the header, an existing one (a resumed run's) keeps its trusted records and loses
// its torn tail. Every record is one write, then fsync. Errors (a directory that takes no file, a full disk) are
// InputError lines naming the file; after a failed append the log is cut back to the records before it.
class ResumeLogWriter {
 public:
  ResumeLogWriter(std::string option, std::string path, Json identity);
  ~ResumeLogWriter();
  ResumeLogWriter(const ResumeLogWriter&) = delete;
  ResumeLogWriter& operator=(const ResumeLogWriter&) = delete;
  void open();
  void append(std::size_t index, const PointResult& result);
  // After an error: a log that this writer made and that holds no point goes, with the folders open() made for it,
  // so that a run that failed on bad input leaves nothing behind. A log with points stays (for --resume).
  void abandon();

 private:
  void write_record(const std::string& bytes);
  [[noreturn]] void fail(const std::string& what, int error) const;
  std::string option_;
  std::string path_;
  Json identity_;
  int fd_{-1};
  off_t size_{0};
  bool made_{false};               // the file is this writer's
  std::size_t appended_{0};        // points
  std::vector<std::string> dirs_;  // folders open() made, deepest first
};

}  // namespace brickyard
