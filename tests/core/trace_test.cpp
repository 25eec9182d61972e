#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "core/job_tree.hpp"
#include "core/rng.hpp"
#include "core/trace.hpp"
#include "tests/support/temp_path.hpp"

namespace brickyard {
namespace {

std::string temp_path(const std::string& name) { return test::unique_temp_path(name).string(); }

Trace small_trace(int frames = 5) {
  Trace t;
  TraceHeader& h = t.header;
  h.gpu = "Test GPU";
  h.driver = "1.0";
  h.cuda = "13.0";
  h.date = "2026-12-13T00:00:00Z";
  h.command = "brickyard trace --out 'a b'\nsecond line \\ backslash";
  h.volume_source = "synthetic:shells seed=1";
  h.transfer_function = "ct";
  h.renderer = "test";
  h.volume = {40, 40, 30};
  h.brick_size = 20;
  h.image_width = 64;
  h.image_height = 48;
  h.fov_y_deg = 30.5;
  h.step = 0.7;
  h.camera.frames = frames;
  h.camera.seed = 9;
  h.camera.volume = h.volume;
  h.camera.candidates = 7;      // every field holds a value other than its default, so that a reader that skips
  h.camera.max_distance = 1.7;  // one, or reads it into another, is caught by the round trip
  h.camera.max_step = 0.021;
  h.voxel_bytes = 4;
  h.max_depth = 2;
  h.limits.max_depth = 3;
  h.limits.min_edge = 4;
  const BrickGrid grid(h.volume, h.brick_size);
  t.brick_offset.push_back(0);
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    for (const JobBox& j : reachable_boxes(grid, BrickId(b), h.max_depth, h.limits)) t.boxes.push_back(j);
    t.brick_offset.push_back(static_cast<std::int32_t>(t.boxes.size()));
  }
  t.frames = frames;
  Rng rng(3);
  for (std::size_t i = 0; i < static_cast<std::size_t>(frames) * t.boxes.size(); ++i) {
    t.cost_ms.push_back(static_cast<float>(rng.uniform(0.001, 40.0)));
  }
  for (int f = 0; f < frames; ++f) t.poses.push_back({{-10.0 - f, 3, 4}, {20, 20.5, 15}});
  return t;
}

void expect_same_header(const TraceHeader& r, const TraceHeader& t) {
  EXPECT_EQ(r.gpu, t.gpu);
  EXPECT_EQ(r.driver, t.driver);
  EXPECT_EQ(r.cuda, t.cuda);
  EXPECT_EQ(r.date, t.date);
  EXPECT_EQ(r.command, t.command);
  EXPECT_EQ(r.volume_source, t.volume_source);
  EXPECT_EQ(r.transfer_function, t.transfer_function);
  EXPECT_EQ(r.renderer, t.renderer);
  EXPECT_EQ(r.encoded_from, t.encoded_from);
  EXPECT_EQ(r.volume, t.volume);
  EXPECT_EQ(r.voxel_bytes, t.voxel_bytes);
  EXPECT_EQ(r.brick_size, t.brick_size);
  EXPECT_EQ(r.image_width, t.image_width);
  EXPECT_EQ(r.image_height, t.image_height);
  EXPECT_EQ(r.fov_y_deg, t.fov_y_deg);
  EXPECT_EQ(r.step, t.step);
  EXPECT_EQ(r.camera.volume, t.camera.volume);
  EXPECT_EQ(r.camera.frames, t.camera.frames);
  EXPECT_EQ(r.camera.seed, t.camera.seed);
  EXPECT_EQ(r.camera.candidates, t.camera.candidates);
  EXPECT_EQ(r.camera.max_distance, t.camera.max_distance);
  EXPECT_EQ(r.camera.max_step, t.camera.max_step);
  EXPECT_EQ(r.max_depth, t.max_depth);
  EXPECT_EQ(r.limits.max_depth, t.limits.max_depth);
  EXPECT_EQ(r.limits.min_edge, t.limits.min_edge);
}

TEST(Trace, RoundTripsExactlyWithFloat32Costs) {
  const Trace t = small_trace();
  const std::string p = temp_path("brickyard_trace_f32.bytrace");
  write_trace(p, t);
  const Trace r = read_trace(p);
  expect_same_header(r.header, t.header);
  EXPECT_EQ(r.boxes, t.boxes);
  EXPECT_EQ(r.brick_offset, t.brick_offset);
  EXPECT_EQ(r.cost_ms, t.cost_ms);
  EXPECT_EQ(r.poses, t.poses);
  EXPECT_EQ(r.frames, t.frames);
  std::filesystem::remove(p);
}

TEST(Trace, Float16CostsHalveTheSizeAndRoundWithinTwoToTheMinusEleven) {
  const Trace t = small_trace();
  const std::string p32 = temp_path("brickyard_trace_a.bytrace"), p16 = temp_path("brickyard_trace_b.bytrace");
  write_trace(p32, t, CostEncoding::float32);
  write_trace(p16, t, CostEncoding::float16);
  const auto costs_bytes = static_cast<std::uintmax_t>(t.cost_ms.size());
  EXPECT_EQ(std::filesystem::file_size(p32) - std::filesystem::file_size(p16), 2 * costs_bytes);
  const Trace r = read_trace(p16);
  for (std::size_t i = 0; i < t.cost_ms.size(); ++i) {
    ASSERT_NEAR(r.cost_ms[i], t.cost_ms[i], t.cost_ms[i] * (1.0 / 2048) + 1e-7) << i;
  }
  std::filesystem::remove(p32);
  std::filesystem::remove(p16);
}

// Costs spread log-uniformly over [lo, hi] ms, one in ten of them 0.
void set_log_uniform_costs(Trace& t, double lo, double hi, std::uint64_t seed) {
  Rng rng(seed);
  for (float& c : t.cost_ms) {
    c = rng.uniform01() < 0.1 ? 0.0f : static_cast<float>(std::exp(rng.uniform(std::log(lo), std::log(hi))));
  }
}

// The smallest and largest positive cost, found here without the library's log8 code.
std::pair<float, float> positive_range(const std::vector<float>& costs) {
  float lo = 1e30f, hi = 0;
  for (const float c : costs) {
    if (c > 0) lo = std::min(lo, c), hi = std::max(hi, c);
  }
  return {lo, hi};
}

TEST(Trace, Log8CostsTakeOneByteAndRoundWithinHalfAStepOfTheFilesOwnRangeInLogSpace) {
  Trace t = small_trace(40);
  set_log_uniform_costs(t, 0.002, 0.5, 11);  // more than two decades
  t.header.encoded_from = "float32 trace x.bytrace (1 bytes)\nsecond line";
  const std::string p32 = temp_path("brickyard_trace_l32.bytrace"), p8 = temp_path("brickyard_trace_l8.bytrace");
  write_trace(p32, t, CostEncoding::float32);
  write_trace(p8, t, CostEncoding::log8);
  // 3 bytes less per cost, 16 more for the range (f64 lo_ms, f64 step).
  EXPECT_EQ(std::filesystem::file_size(p32) - std::filesystem::file_size(p8), 3 * t.cost_ms.size() - 16);
  const Trace r = read_trace(p8);
  expect_same_header(r.header, t.header);
  EXPECT_EQ(r.boxes, t.boxes);
  EXPECT_EQ(r.poses, t.poses);
  EXPECT_EQ(read_trace_summary(p8).encoding, CostEncoding::log8);
  // The bound from the range alone: a cost lies within step/2 of its code in log space, so its relative error is at
  // most exp(step/2) - 1, plus the float32 rounding of the decoded value (2^-24, doubled for slack).
  const auto [lo, hi] = positive_range(t.cost_ms);
  ASSERT_GT(hi / lo, 100.0f);
  const double step = std::log(static_cast<double>(hi) / lo) / 254;
  const double bound = std::expm1(step / 2) + std::ldexp(1.0, -23);
  double worst = 0;
  std::set<float> values;
  for (std::size_t i = 0; i < t.cost_ms.size(); ++i) {
    if (t.cost_ms[i] == 0) {
      ASSERT_EQ(r.cost_ms[i], 0.0f) << i;
      continue;
    }
    const double e = std::abs(static_cast<double>(r.cost_ms[i]) / t.cost_ms[i] - 1);
    ASSERT_LE(e, bound) << i << ": " << t.cost_ms[i] << " read as " << r.cost_ms[i];
    worst = std::max(worst, e);
    values.insert(r.cost_ms[i]);
  }
  EXPECT_LE(values.size(), 255u);
  EXPECT_GT(worst, 0.8 * bound);  // thousands of costs: some lie near the middle between two codes
  std::filesystem::remove(p32);
  std::filesystem::remove(p8);
}

TEST(Trace, Log8DecodesTheSmallestAndLargestCostAndZeroExactly) {
  Trace t = small_trace(4);
  set_log_uniform_costs(t, 0.004, 0.2, 12);
  t.cost_ms[5] = 0.0033f;  // the committed 352^3 trace's range
  t.cost_ms[t.cost_ms.size() - 2] = 0.242f;
  t.cost_ms[0] = 0.0f;
  const std::string p = temp_path("brickyard_trace_ends.bytrace");
  write_trace(p, t, CostEncoding::log8);
  Trace r = read_trace(p);
  EXPECT_EQ(r.cost_ms[5], 0.0033f);
  EXPECT_EQ(r.cost_ms[t.cost_ms.size() - 2], 0.242f);
  EXPECT_EQ(r.cost_ms[0], 0.0f);
  // One cost value (step 0), and no positive cost at all, round trip exactly.
  for (const float c : {0.017f, 0.0f}) {
    std::fill(t.cost_ms.begin(), t.cost_ms.end(), c);
    t.cost_ms[1] = 0.0f;
    write_trace(p, t, CostEncoding::log8);
    r = read_trace(p);
    EXPECT_EQ(r.cost_ms, t.cost_ms) << c;
  }
  std::filesystem::remove(p);
}

// Overwrites bytes at `at` (from the end when negative) and writes a valid checksum.
void patch_bytes(const std::string& path, std::int64_t at, const void* data, std::size_t size) {
  std::string bytes = [&] {
    std::ifstream f(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  }();
  const auto pos = static_cast<std::size_t>(at >= 0 ? at : static_cast<std::int64_t>(bytes.size()) + at);
  std::memcpy(bytes.data() + pos, data, size);
  const std::uint32_t crc =
      crc32(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()) + 40, bytes.size() - 40));
  std::memcpy(bytes.data() + 36, &crc, 4);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

TEST(Trace, AMalformedLog8RangeIsRefusedNamingWhatIsWrong) {
  const Trace t = small_trace();
  const std::string p = temp_path("brickyard_trace_range.bytrace");
  const auto range_at = -static_cast<std::int64_t>(t.cost_ms.size() + 16);  // f64 lo_ms, f64 step, then the codes
  const double nan = std::nan(""), inf = HUGE_VAL;
  const std::vector<std::tuple<double, double, std::string>> cases{
      {nan, 0.01, "log8 cost range: expected lo_ms a positive number float32 holds, got nan"},
      {0.0, 0.01, "log8 cost range: expected lo_ms a positive number float32 holds, got 0"},
      {-1.0, 0.01, "log8 cost range: expected lo_ms a positive number float32 holds, got -1"},
      {inf, 0.01, "log8 cost range: expected lo_ms a positive number float32 holds, got inf"},
      {1e-300, 0.01, "log8 cost range: expected lo_ms a positive number float32 holds, got 1e-300"},
      {0.003, nan, "log8 cost range: expected step a finite number >= 0, got nan"},
      {0.003, -0.01, "log8 cost range: expected step a finite number >= 0, got -0.01"},
      {0.003, inf, "log8 cost range: expected step a finite number >= 0, got inf"},
      // e^254 ms: code 255 would be infinite as a float32 cost.
      {1.0, 1.0, "log8 cost range: expected code 255 within float32, got lo_ms 1 and step 1"}};
  // data/read_trace.py refuses the same ranges (where numpy is there): it exits non-zero.
  const bool numpy = std::system("/usr/bin/python3 -c 'import numpy' > /dev/null 2>&1") == 0;
  const std::string python_reads = std::string("/usr/bin/python3 -c 'import sys; sys.path.insert(0, \"") +
                                   BRICKYARD_SOURCE_DIR + "/data\"); from read_trace import read_trace; " +
                                   "read_trace(sys.argv[1])' " + p + " > /dev/null 2>&1";
  for (const auto& [lo, step, message] : cases) {
    write_trace(p, t, CostEncoding::log8);
    ASSERT_NO_THROW(read_trace(p));
    if (numpy) {
      ASSERT_EQ(std::system(python_reads.c_str()), 0);
    }
    const double range[2] = {lo, step};
    patch_bytes(p, range_at, range, sizeof range);
    try {
      (void)read_trace(p);
      ADD_FAILURE() << lo << ", " << step << " was accepted";
    } catch (const TraceError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(p + ": " + message, 0), 0u) << e.what();
    }
    if (numpy) {
      EXPECT_NE(std::system(python_reads.c_str()), 0) << "read_trace.py accepted " << lo << ", " << step;
    }
  }
  // A file cut inside its range or its codes is truncated; an encoding this reader does not know is named.
  for (const std::uintmax_t cut : {std::uintmax_t{1}, t.cost_ms.size() + 8}) {
    write_trace(p, t, CostEncoding::log8);
    std::filesystem::resize_file(p, std::filesystem::file_size(p) - cut);
    try {
      (void)read_trace(p);
      ADD_FAILURE() << "a log8 trace cut by " << cut << " bytes was accepted";
    } catch (const TraceError& e) {
      EXPECT_NE(std::string(e.what()).find(p + ": truncated"), std::string::npos) << e.what();
    }
  }
  write_trace(p, t, CostEncoding::log8);
  const std::uint32_t four = 4;
  patch_bytes(p, 12, &four, 4);
  try {
    (void)read_trace(p);
    ADD_FAILURE() << "encoding 4 was accepted";
  } catch (const TraceError& e) {
    EXPECT_EQ(std::string(e.what()), p + ": unknown cost encoding 4 (expected 1 = float32, 2 = float16 or 3 = log8)");
  }
  std::filesystem::remove(p);
}

TEST(Log8, EncodesToTheNearestCodeInLogSpace) {
  const Log8Range r{0.01, std::log(100.0) / 254};  // codes 1..255 span 0.01 .. 1 ms
  EXPECT_EQ(log8_encode(0.0f, r), 0);
  EXPECT_EQ(log8_encode(0.01f, r), 1);
  EXPECT_EQ(log8_encode(1.0f, r), 255);
  EXPECT_EQ(log8_encode(0.1f, r), 128);  // the geometric middle: ln 10 / ln 100 * 254 = 127 steps
  // Just below and above the midpoint in log space between codes 128 and 129 (hand: 0.1 * exp(step/2)).
  const double mid = 0.1 * std::exp(r.step / 2);
  EXPECT_EQ(log8_encode(static_cast<float>(mid * (1 - 1e-6)), r), 128);
  EXPECT_EQ(log8_encode(static_cast<float>(mid * (1 + 1e-6)), r), 129);
  EXPECT_EQ(log8_encode(0.001f, r), 1);  // below the range: its end codes
  EXPECT_EQ(log8_encode(5.0f, r), 255);
  EXPECT_FLOAT_EQ(log8_decode(128, r), 0.1f);
  EXPECT_EQ(log8_decode(0, r), 0.0f);
  const std::array<float, 4> costs{0.0f, 0.05f, 0.02f, 0.08f};
  const Log8Range got = log8_range(costs);
  EXPECT_EQ(got.lo_ms, 0.02f);
  EXPECT_DOUBLE_EQ(got.step, std::log(4.0) / 254);  // hand: ln(0.08/0.02)/254
  EXPECT_EQ(log8_range(std::array<float, 2>{0.0f, 0.0f}).step, 0.0);
  EXPECT_EQ(parse_cost_encoding("log8"), CostEncoding::log8);
  EXPECT_EQ(parse_cost_encoding("float8"), std::nullopt);
  EXPECT_STREQ(to_string(CostEncoding::float16), "float16");
}

TEST(Trace, ATruncatedFileIsRefusedWithAClearError) {
  const Trace t = small_trace();
  const std::string p = temp_path("brickyard_trace_trunc.bytrace");
  write_trace(p, t, CostEncoding::float16);
  const auto full = std::filesystem::file_size(p);
  for (const std::uintmax_t keep : {full - 1, full / 2, std::uintmax_t{41}, std::uintmax_t{12}, std::uintmax_t{0}}) {
    write_trace(p, t, CostEncoding::float16);
    std::filesystem::resize_file(p, keep);
    try {
      read_trace(p);
      FAIL() << "a trace cut to " << keep << " bytes was accepted";
    } catch (const TraceError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(p + ": ", 0), 0u) << m;
      EXPECT_NE(m.find("truncated"), std::string::npos) << m;
    }
  }
  std::filesystem::remove(p);
}

TEST(Trace, ACorruptedByteAnywhereIsRefused) {
  const Trace t = small_trace();
  const std::string p = temp_path("brickyard_trace_corrupt.bytrace");
  write_trace(p, t, CostEncoding::float16);
  const auto size = static_cast<std::streamoff>(std::filesystem::file_size(p));
  for (const std::streamoff at : {std::streamoff{0}, std::streamoff{9}, std::streamoff{45}, size / 2, size - 1}) {
    write_trace(p, t, CostEncoding::float16);
    {
      std::fstream f(p, std::ios::binary | std::ios::in | std::ios::out);
      f.seekg(at);
      char c = 0;
      f.get(c);
      f.seekp(at);
      f.put(static_cast<char>(c ^ 0x5A));
    }
    EXPECT_THROW(read_trace(p), TraceError) << "byte " << at;
  }
  std::filesystem::remove(p);
  EXPECT_THROW(read_trace(temp_path("brickyard_no_such_trace.bytrace")), TraceError);
}

TEST(Trace, WriterRefusesInconsistentTraces) {
  Trace t = small_trace();
  t.cost_ms.pop_back();
  EXPECT_THROW(write_trace(temp_path("x.bytrace"), t), TraceError);
  t = small_trace();
  t.cost_ms[3] = -1.0f;
  EXPECT_THROW(write_trace(temp_path("x.bytrace"), t), TraceError);
  t = small_trace();
  t.cost_ms[3] = 70000.0f;  // beyond float16
  EXPECT_NO_THROW(write_trace(temp_path("x.bytrace"), t, CostEncoding::float32));
  EXPECT_THROW(write_trace(temp_path("x.bytrace"), t, CostEncoding::float16), TraceError);
  t = small_trace();
  std::swap(t.boxes[1], t.boxes[2]);
  EXPECT_THROW(write_trace(temp_path("x.bytrace"), t), TraceError);
  std::filesystem::remove(temp_path("x.bytrace"));
}

TEST(Trace, WriterRefusesATraceWhoseHeaderDisagreesWithItsContent) {
  Trace t = small_trace();
  t.header.camera.frames = 4;  // the trace holds 5
  EXPECT_THROW(write_trace(temp_path("x.bytrace"), t), TraceError);
  t = small_trace();
  t.boxes.erase(t.boxes.begin());  // brick 0 without its whole-brick box
  for (std::size_t b = 1; b < t.brick_offset.size(); ++b) --t.brick_offset[b];
  t.cost_ms.resize(static_cast<std::size_t>(t.frames) * t.boxes.size());
  EXPECT_THROW(write_trace(temp_path("x.bytrace"), t), TraceError);
  t = small_trace();
  t.poses[2].focus = t.poses[2].eye;
  EXPECT_THROW(write_trace(temp_path("x.bytrace"), t), TraceError);
  std::filesystem::remove(temp_path("x.bytrace"));
}

// Replaces `from` by `to` (of the same length) in the file's text header and writes a valid checksum, as a tool that
// edits traces might: the reader must still refuse values the rest of brickyard would trip over.
void edit_header(const std::string& path, const std::string& from, const std::string& to) {
  ASSERT_EQ(from.size(), to.size());
  std::string bytes = [&] {
    std::ifstream f(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  }();
  const auto at = bytes.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  bytes.replace(at, from.size(), to);
  const std::uint32_t crc =
      crc32(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()) + 40, bytes.size() - 40));
  std::memcpy(bytes.data() + 36, &crc, 4);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

TEST(Trace, AHeaderValueOutOfRangeIsRefusedNamingTheFileAndTheKey) {
  const std::string p = temp_path("brickyard_trace_edit.bytrace");
  const std::vector<std::array<std::string, 3>> cases{
      {"camera.frames=5\n", "camera.frames=4\n", "header camera.frames is 4 but the trace holds 5 frames"},
      {"fov_y_deg=30.5\n", "fov_y_deg=0000\n", "header fov_y_deg: expected degrees in (0, 180), got 0"},
      {"step=0.69999999999999996\n", "step=1.0000000000000e-10\n", "header step: expected voxels in [0.001, 1000]"},
      {"camera.candidates=7\n", "camera.candidates=0\n", "header camera.candidates: expected >= 1, got 0"},
      {"camera.max_distance=1.7\n", "camera.max_distance=0.5\n", "header camera.max_distance: expected a finite"},
      {"voxel_bytes=4\n", "voxel_bytes=3\n", "header voxel_bytes: expected 1, 2 or 4, got 3"},
      {"image=64,48\n", "image=64,00\n", "header image: expected W,H in [1, 32768], got 64,0"},
      {"limits.min_edge=4\n", "limits.min_edge=0\n", "header limits.min_edge: expected >= 1, got 0"}};
  for (const auto& [from, to, message] : cases) {
    write_trace(p, small_trace());
    ASSERT_NO_THROW(read_trace(p));
    edit_header(p, from, to);
    try {
      (void)read_trace(p);
      ADD_FAILURE() << to << " was accepted";
    } catch (const TraceError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(p + ": " + message, 0), 0u) << e.what();
    }
  }
  std::filesystem::remove(p);
}

TEST(Trace, TheSummaryReadsTheHeaderAndFrameCountWithoutTheCosts) {
  const Trace t = small_trace();
  const std::string p = temp_path("brickyard_trace_summary.bytrace");
  write_trace(p, t);
  const TraceSummary s = read_trace_summary(p);
  EXPECT_EQ(s.frames, t.frames);
  expect_same_header(s.header, t.header);
  // The checksum is read_trace's to check: a flipped cost byte passes here and not there.
  {
    std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-1, std::ios::end);
    f.put('\x7f');
  }
  EXPECT_NO_THROW((void)read_trace_summary(p));
  EXPECT_THROW((void)read_trace(p), TraceError);
  // Sizes and header values are checked.
  std::filesystem::resize_file(p, std::filesystem::file_size(p) - 1);
  EXPECT_THROW((void)read_trace_summary(p), TraceError);
  write_trace(p, t);
  edit_header(p, "camera.frames=5\n", "camera.frames=4\n");
  EXPECT_THROW((void)read_trace_summary(p), TraceError);
  EXPECT_THROW((void)read_trace_summary(temp_path("brickyard_no_such_trace.bytrace")), TraceError);
  std::filesystem::remove(p);
}

TEST(Trace, ADirectoryIsRefusedAsOne) {
  try {
    (void)read_trace(std::filesystem::temp_directory_path().string());
    FAIL() << "a directory was read as a trace";
  } catch (const TraceError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory, not a trace file"), std::string::npos) << e.what();
  }
}

TEST(Trace, FindsEveryBoxAtItsIndexAndNothingElse) {
  const Trace t = small_trace();
  for (std::size_t i = 0; i < t.boxes.size(); ++i) ASSERT_EQ(t.find(t.boxes[i]), i);
  EXPECT_FALSE(t.find(JobBox{BrickId(0), {3, 0, 0}, {0, 0, 0}}).has_value());  // deeper than K
  EXPECT_FALSE(t.find(JobBox{BrickId(99), {0, 0, 0}, {0, 0, 0}}).has_value());
}

TEST(ReachableBoxes, ACubeBrickReaches27BoxesWithinThreeLevels) {
  const BrickGrid grid({704, 704, 704}, 352);
  const std::vector<JobBox> boxes = reachable_boxes(grid, BrickId(0), 3, SplitLimits{});
  std::array<int, 4> per_depth{};
  for (const JobBox& b : boxes) ++per_depth[static_cast<std::size_t>(b.depth())];
  // 1 root; 3 axes × 2 halves; then the two remaining tied axes: levels (1,1,0) and permutations × 4; (1,1,1) × 8.
  EXPECT_EQ(per_depth, (std::array<int, 4>{1, 6, 12, 8}));
  EXPECT_EQ(boxes.front(), (JobBox{BrickId(0), {0, 0, 0}, {0, 0, 0}}));
  for (std::size_t i = 1; i < boxes.size(); ++i) EXPECT_TRUE(trace_box_less(boxes[i - 1], boxes[i]));
}

TEST(ReachableBoxes, AFlatEdgeBrickHasFewerTiesAndFewerBoxes) {
  // 1024 = 352 + 352 + 320: brick (0, 0, 2) is 352 × 352 × 320. x and y tie at depth 0 (4 boxes), then the other
  // one of them (4 boxes at levels (1,1,0)), then z (8 boxes).
  const BrickGrid grid({1024, 1024, 1024}, 352);
  const BrickId b = grid.id({0, 0, 2});
  EXPECT_EQ(reachable_boxes(grid, b, 3, SplitLimits{}).size(), 17u);
  EXPECT_EQ(reachable_boxes(grid, b, 0, SplitLimits{}).size(), 1u);
  // A min edge of 100 stops the 176 → 88 halving: only depth ≤ 2 boxes remain, and z's 320 → 160 split.
  SplitLimits coarse;
  coarse.min_edge = 100;
  for (const JobBox& j : reachable_boxes(grid, b, 6, coarse)) {
    const VoxelBox v = job_voxels(grid, j);
    for (int a = 0; a < 3; ++a) EXPECT_GE(v.extent(a), 100);
  }
}

TEST(ReachableBoxes, ContainsEveryLeafTheJobForestProducesUnderAnyViewSequence) {
  const BrickGrid grid({100, 90, 64}, 50);  // bricks 50×50×50, 50×40×50, 50×50×14, ...: ties and odd halves
  SplitLimits limits;
  limits.max_depth = 4;
  limits.min_edge = 4;
  std::set<std::tuple<int, int, int, int, unsigned, unsigned, unsigned>> reachable;
  for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
    for (const JobBox& j : reachable_boxes(grid, BrickId(b), 4, limits)) {
      reachable.insert({j.brick.value(), j.level[0], j.level[1], j.level[2], j.index[0], j.index[1], j.index[2]});
    }
  }
  JobForest forest(grid, 1.0);
  Rng rng(17);
  std::size_t seen = 0;
  for (int frame = 0; frame < 300; ++frame) {
    const Vec3 view{rng.normal(), rng.normal(), rng.normal()};
    std::vector<double> est;
    for (std::size_t i = 0; i < forest.job_count(); ++i) est.push_back(rng.uniform(0.0, 4.0));
    forest.set_estimates(est);
    forest.update(rng.uniform(0.05, 2.0), view, limits);
    for (const Job& j : forest.jobs()) {
      ++seen;
      ASSERT_TRUE(reachable.contains({j.box.brick.value(), j.box.level[0], j.box.level[1], j.box.level[2],
                                      j.box.index[0], j.box.index[1], j.box.index[2]}));
    }
  }
  EXPECT_GT(seen, 3000u);
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(crc32(std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size())), 0xCBF43926u);
}

TEST(Float16, ConvertsExactValuesAndRoundsToNearestEven) {
  EXPECT_EQ(float_to_half(1.0f), 0x3C00);
  EXPECT_EQ(float_to_half(65504.0f), 0x7BFF);
  EXPECT_EQ(float_to_half(65520.0f), 0x7C00);               // rounds up to infinity
  EXPECT_EQ(float_to_half(std::ldexp(1.0f, -24)), 0x0001);  // smallest subnormal
  EXPECT_EQ(float_to_half(std::ldexp(1.0f, -26)), 0x0000);
  EXPECT_EQ(float_to_half(1.0f + std::ldexp(1.0f, -11)), 0x3C00);  // halfway: to even
  EXPECT_EQ(float_to_half(1.0f + 3 * std::ldexp(1.0f, -11)), 0x3C02);
  EXPECT_EQ(float_to_half(-2.0f), 0xC000);
  for (std::uint32_t h = 0; h < 0x7C00; ++h) {
    ASSERT_EQ(float_to_half(half_to_float(static_cast<std::uint16_t>(h))), h);
  }
}

// data/read_trace.py, run as a script (its key=value summary) and as a module (every cost, printed exactly), against
// the C++ reader on the same file.
void expect_python_reads_as_cpp(CostEncoding encoding) {
  Trace t = small_trace(3);
  if (encoding == CostEncoding::log8) set_log_uniform_costs(t, 0.003, 0.25, 13);
  const std::string p = temp_path("brickyard_trace_py.bytrace"), out = temp_path("brickyard_trace_py.txt");
  const std::string costs_out = temp_path("brickyard_trace_py_costs.txt");
  write_trace(p, t, encoding);
  const std::string cmd =
      std::string("/usr/bin/python3 ") + BRICKYARD_SOURCE_DIR + "/data/read_trace.py " + p + " > " + out;
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string costs_cmd = std::string("/usr/bin/python3 -c 'import sys; sys.path.insert(0, \"") +
                                BRICKYARD_SOURCE_DIR + "/data\"); from read_trace import read_trace; " +
                                "[print(repr(float(c))) for c in read_trace(sys.argv[1])[\"costs\"].ravel()]' " + p +
                                " > " + costs_out;
  ASSERT_EQ(std::system(costs_cmd.c_str()), 0);
  std::ifstream f(out);
  std::map<std::string, std::string> kv;
  for (std::string line; std::getline(f, line);) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  const Trace r = read_trace(p);
  double sum = 0;
  for (const float c : r.cost_ms) sum += c;
  EXPECT_EQ(kv["frames"], "3");
  EXPECT_EQ(kv["boxes"], std::to_string(t.boxes.size()));
  EXPECT_EQ(kv["bricks"], std::to_string(t.brick_offset.size() - 1));
  EXPECT_NEAR(std::stod(kv["cost_sum"]), sum, 1e-6 * sum);
  EXPECT_EQ(kv["last_box"],
            std::to_string(t.boxes.back().brick.value()) + " " + std::to_string(t.boxes.back().level[0]) + "," +
                std::to_string(t.boxes.back().level[1]) + "," + std::to_string(t.boxes.back().level[2]));
  EXPECT_EQ(kv["brick_size"], "20");
  EXPECT_EQ(kv["eye0"], "-10.0,3.0,4.0");
  EXPECT_EQ(kv["gpu"], "Test GPU");
  EXPECT_EQ(kv["driver"], "1.0");
  EXPECT_EQ(kv["cuda"], "13.0");
  EXPECT_EQ(kv["date"], "2026-12-13T00:00:00Z");
  EXPECT_EQ(kv["command"], "brickyard trace --out 'a b'\\nsecond line \\\\ backslash");  // escaped, one line
  // Every cost: equal, up to one float32 rounding where numpy's exp and the C library's differ in the last bit.
  std::ifstream cf(costs_out);
  std::size_t n = 0;
  for (std::string line; std::getline(cf, line); ++n) {
    ASSERT_LT(n, r.cost_ms.size());
    EXPECT_NEAR(std::stod(line), r.cost_ms[n], std::ldexp(r.cost_ms[n], -23)) << n;
  }
  EXPECT_EQ(n, r.cost_ms.size());
  std::filesystem::remove(p);
  std::filesystem::remove(out);
  std::filesystem::remove(costs_out);
}

TEST(TracePythonReader, ReadsTheSameNumbersWithNumpy) {
  if (std::system("/usr/bin/python3 -c 'import numpy' > /dev/null 2>&1") != 0) GTEST_SKIP() << "no python3 with numpy";
  expect_python_reads_as_cpp(CostEncoding::float16);
}

TEST(TracePythonReader, DecodesLog8CostsAsTheCppReaderDoes) {
  if (std::system("/usr/bin/python3 -c 'import numpy' > /dev/null 2>&1") != 0) GTEST_SKIP() << "no python3 with numpy";
  expect_python_reads_as_cpp(CostEncoding::log8);
}

}  // namespace
}  // namespace brickyard
