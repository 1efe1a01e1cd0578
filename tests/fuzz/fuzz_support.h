// Shared by the fuzz targets: the input as a file (the readers take paths), and the one rule they check.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "vxp/formats/error.h"

namespace vxp::fuzz {

// A folder of this process under the temp folder (libFuzzer's -jobs run several processes).
inline const std::filesystem::path& work_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("vxp-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

// Writes `size` bytes to work_dir()/name and returns the path.
inline std::filesystem::path write_input(const std::string& name, const void* data, std::size_t size) {
  const auto path = work_dir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

// Runs `body`: a vxp::Error is the expected answer to a bad input; anything else that escapes (a standard
// exception, bad_alloc from a size taken from the file) is a finding, reported as a crash.
template <typename Body>
void expect_only_vxp_errors(const char* target, Body&& body) {
  try {
    body();
  } catch (const Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: escaped a non-vxp exception: %s\n", target, e.what());
    std::abort();
  }
}

}  // namespace vxp::fuzz
