// A read-only memory mapping of a whole file: pages are read from disk only when touched.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>

namespace vxp {

class MappedFile {
 public:
  // Throws vxp::Error: bad_input if the file is missing or not a regular file, environment if it
  // cannot be mapped.
  explicit MappedFile(const std::filesystem::path& path);
  ~MappedFile();
  MappedFile(MappedFile&& other) noexcept;
  MappedFile& operator=(MappedFile&& other) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  std::span<const std::byte> bytes() const { return {data_, size_}; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  const std::byte* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace vxp
