#pragma once
// What the fuzz targets share: bad input must end in one of the errors the command line reports as bad input (exit
// code 2: InputError, std::invalid_argument, TraceError); any other exception is an internal error (exit code 1) and
// a finding, as is every crash or sanitizer report.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <stdexcept>
#include <string>

#include "core/trace.hpp"
#include "experiments/commands.hpp"

namespace brickyard::fuzz {

inline bool is_input_error(const std::exception& e) {
  return dynamic_cast<const InputError*>(&e) != nullptr || dynamic_cast<const std::invalid_argument*>(&e) != nullptr ||
         dynamic_cast<const TraceError*>(&e) != nullptr;
}

// Runs `body`; an exception other than an input error aborts with its message, so libFuzzer keeps the input.
template <class Body>
void expect_only_input_errors(Body&& body) {
  try {
    body();
  } catch (const std::exception& e) {
    if (is_input_error(e)) return;
    std::fprintf(stderr, "internal error (not an input error): %s\n", e.what());
    std::abort();
  }
}

// A private directory for the files a target writes (one per process, so parallel jobs do not collide).
inline const std::string& scratch_dir() {
  static const std::string dir = [] {
    std::string d = "/tmp/brickyard-fuzz-" + std::to_string(::getpid());
    std::string cmd = "mkdir -p " + d;
    if (std::system(cmd.c_str()) != 0) std::abort();
    return d;
  }();
  return dir;
}

inline std::string write_file(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string path = scratch_dir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) std::abort();
  return path;
}

}  // namespace brickyard::fuzz
