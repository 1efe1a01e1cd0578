// Shared by the fuzz targets: the input as a file held in memory (the readers take paths), and the one rule they
// check.
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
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

// An input held in memory (a memfd) under a file name: the readers take paths, and pick the format by the name's
// extension, so work_dir()/name is a symbolic link to /proc/self/fd/N, made once per name. Each input then costs a
// truncate and a write into memory, no file system work (an ext4 /tmp took a create, a truncate and journal updates
// per input).
class MemoryFile {
 public:
  explicit MemoryFile(const std::string& name) : path_(work_dir() / name) {
    fd_ = ::memfd_create(name.c_str(), MFD_CLOEXEC);
    if (fd_ < 0) fail("memfd_create");
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
    std::filesystem::create_symlink("/proc/self/fd/" + std::to_string(fd_), path_);
  }
  ~MemoryFile() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
    ::close(fd_);
  }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;

  // Replaces the file's bytes; returns its path.
  const std::filesystem::path& hold(const void* data, std::size_t size) {
    if (::ftruncate(fd_, 0) != 0) fail("ftruncate");
    const char* p = static_cast<const char*>(data);
    for (std::size_t done = 0; done < size;) {
      const ssize_t n = ::pwrite(fd_, p + done, size - done, static_cast<off_t>(done));
      if (n <= 0) fail("pwrite");
      done += static_cast<std::size_t>(n);
    }
    return path_;
  }

 private:
  [[noreturn]] static void fail(const char* what) {
    std::perror(what);
    std::abort();
  }
  std::filesystem::path path_;
  int fd_ = -1;
};

// Holds `size` bytes as work_dir()/name (one memory file per name, made on first use) and returns the path.
inline const std::filesystem::path& write_input(const std::string& name, const void* data, std::size_t size) {
  static std::map<std::string, std::unique_ptr<MemoryFile>> files;
  auto& file = files[name];
  if (!file) file = std::make_unique<MemoryFile>(name);
  return file->hold(data, size);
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
