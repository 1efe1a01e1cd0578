// Writes a .vxp package atomically: sections stream into a temporary file beside the target, and only
// commit() (after fsync) renames it over the target. A writer that is destroyed without commit(), that
// throws, or whose process is killed leaves the previous package (or no package) under the target name.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <vector>

#include "vxp/formats/codec.h"
#include "vxp/formats/package_layout.h"
#include "vxp/formats/package_reader.h"

namespace vxp {

class PackageWriter {
 public:
  // Creates the temporary file in the target's folder. Throws vxp::Error (environment) if it cannot.
  explicit PackageWriter(std::filesystem::path target);
  ~PackageWriter();  // removes the temporary file unless committed
  PackageWriter(const PackageWriter&) = delete;
  PackageWriter& operator=(const PackageWriter&) = delete;

  struct SectionOptions {
    pkg::Codec codec = pkg::Codec::zstd;
    int zstd_level = kDefaultZstdLevel;
    std::uint64_t item_count = 0;
    std::uint32_t flags = pkg::kSectionRequired;
  };
  // Encodes and appends a section. A (kind, level) may appear once; a second add of it is a usage error.
  void add(pkg::SectionKind kind, std::uint32_t level, std::span<const std::byte> raw, const SectionOptions& options);
  // Appends a section whose bytes are already encoded (a copy from another package, or pages compressed
  // one by one): `entry` gives codec, raw size, flags and item count; offset and checksum are computed here.
  void add_encoded(const SectionInfo& entry, std::span<const std::byte> stored);
  // Copies every section of `source` for which `keep` returns true, byte for byte (no re-encoding).
  // Checksums are verified on the way, so a corrupted section is never carried into a new package.
  void copy_from(const PackageReader& source, const std::function<bool(const SectionInfo&)>& keep);

  // Writes the TOC and header, flushes to disk and renames the file over the target. Returns the table of
  // contents as written (what a reader of the package will see), so that a stage reports what it wrote
  // without reading the package back.
  std::vector<SectionInfo> commit();

  const std::filesystem::path& target() const { return target_; }

 private:
  void write_at_end(std::span<const std::byte> bytes);
  void pad_to_alignment();
  void check_unique(std::uint32_t kind, std::uint32_t level) const;

  std::filesystem::path target_;
  std::filesystem::path temp_;
  int fd_ = -1;
  std::uint64_t position_ = 0;
  std::vector<pkg::TocEntry> toc_;
  bool committed_ = false;
};

}  // namespace vxp
