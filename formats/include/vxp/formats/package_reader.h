// Reads a .vxp package in place from a memory mapping. Opening validates the header and the table of
// contents (their checksums, every offset and size against the file, alignment, overlaps, versions);
// sections are then read one at a time and only the bytes of the section asked for are touched.
//
// Safe on untrusted input: every failure is a vxp::Error naming the file and the section, never a crash.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "vxp/formats/mapped_file.h"
#include "vxp/formats/package_layout.h"

namespace vxp {

struct SectionInfo {
  pkg::SectionKind kind;
  std::uint32_t level;  // pkg::kNoLevel for sections of the whole object
  std::uint64_t offset;
  std::uint64_t stored_size;
  std::uint64_t raw_size;
  pkg::Codec codec;
  std::uint32_t flags;
  std::uint64_t checksum;
  std::uint64_t item_count;
  bool known;  // false for an optional kind this reader does not know (skipped, but kept when rewriting)

  std::string label() const { return pkg::section_label(static_cast<std::uint32_t>(kind), level); }
};

class PackageReader {
 public:
  // Throws vxp::Error (bad_input) for anything that is not a valid package of a major version this
  // reader knows; the message names the file and what is wrong.
  explicit PackageReader(const std::filesystem::path& path);

  const std::filesystem::path& path() const { return file_.path(); }
  std::uint16_t major() const { return major_; }
  std::uint16_t minor() const { return minor_; }
  std::uint64_t file_size() const { return file_.bytes().size(); }

  // Every section in file order, unknown optional ones included (known == false).
  const std::vector<SectionInfo>& sections() const { return sections_; }
  // The section of `kind` at `level`, or nullptr.
  const SectionInfo* find(pkg::SectionKind kind, std::uint32_t level = pkg::kNoLevel) const;
  // The levels that have a section of `kind`, ascending.
  std::vector<std::uint32_t> levels(pkg::SectionKind kind) const;

  // The stored bytes of a section after verifying their checksum.
  std::span<const std::byte> stored(const SectionInfo& section) const;
  // The decoded bytes of a section (checksum verified, then decoded to exactly raw_size bytes).
  std::vector<std::byte> read(const SectionInfo& section) const;
  // `size` stored bytes at `offset` inside a section, without verifying the section checksum: for items
  // that carry a checksum of their own (lookup pages). Throws if the range leaves the section.
  std::span<const std::byte> stored_range(const SectionInfo& section, std::uint64_t offset, std::uint64_t size) const;

  // "FILE: lod_points[9]" for messages about a section.
  std::string where(const SectionInfo& section) const;

  // Checks the only bytes no checksum covers: everything between the header, the sections and the TOC is
  // padding, which is zero (SPEC.md, "Conventions"). Throws bad_input naming the offset of the first non-zero
  // byte and what it follows. Touches every padding byte once (under 64 per section in what a vxp writer
  // makes); opening a package does not call it, `vxp inspect --verify` does.
  void verify_padding() const;

 private:
  void parse_header_and_toc();

  MappedFile file_;
  std::uint16_t major_ = 0;
  std::uint16_t minor_ = 0;
  std::uint64_t toc_offset_ = 0;
  std::vector<SectionInfo> sections_;
};

}  // namespace vxp
