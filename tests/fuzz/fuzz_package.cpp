// Fuzz target: the package reader. Each input is written to a file and read as `vxp inspect --verify` reads it
// (open, the summary, every section's checksum and decoding, every cross-reference), twice: as it is, and with
// every checksum recomputed (file size, header, TOC, sections, the pages of uncompressed page directories), so
// that mutations get past the checksums into the section decoders and the cross-reference checks.
#include <cstring>
#include <vector>

#include "fuzz_support.h"
#include "tools/inspect/inspect.h"
#include "vxp/formats/codec.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/package_layout.h"
#include "vxp/formats/package_reader.h"

namespace {

using namespace vxp;

template <typename T>
bool load(const std::vector<std::byte>& bytes, std::uint64_t at, T& value) {
  if (at > bytes.size() || sizeof(T) > bytes.size() - at) return false;
  std::memcpy(&value, bytes.data() + at, sizeof(T));
  return true;
}

template <typename T>
void store(std::vector<std::byte>& bytes, std::uint64_t at, const T& value) {
  std::memcpy(bytes.data() + at, &value, sizeof(T));
}

bool inside(const std::vector<std::byte>& bytes, std::uint64_t at, std::uint64_t size) {
  return at <= bytes.size() && size <= bytes.size() - at;
}

// Recomputes what a writer would have: returns false when the input has no usable header and TOC.
bool fix_checksums(std::vector<std::byte>& bytes) {
  pkg::Header h;
  if (!load(bytes, 0, h) || h.magic != pkg::kMagic) return false;
  h.file_size = bytes.size();
  const std::uint64_t entry = h.toc_entry_size;
  if (entry < pkg::kTocEntrySize || entry > 4096 || h.toc_count > 4096 ||
      !inside(bytes, h.toc_offset, h.toc_count * entry))
    return false;
  std::vector<pkg::TocEntry> toc(h.toc_count);
  for (std::uint64_t i = 0; i < h.toc_count; ++i) load(bytes, h.toc_offset + i * entry, toc[i]);
  // Pages of uncompressed page directories, before the lookup_pages section checksum that covers them.
  for (const auto& d : toc) {
    if (d.kind != static_cast<std::uint32_t>(pkg::SectionKind::page_directory) || d.codec != 0) continue;
    for (const auto& p : toc) {
      if (p.kind != static_cast<std::uint32_t>(pkg::SectionKind::lookup_pages) || p.level != d.level) continue;
      if (!inside(bytes, d.offset, d.stored_size) || !inside(bytes, p.offset, p.stored_size)) continue;
      for (std::uint64_t at = sizeof(PageDirectoryHeader); at + sizeof(PageEntry) <= d.stored_size;
           at += sizeof(PageEntry)) {
        PageEntry e;
        load(bytes, d.offset + at, e);
        if (e.offset > p.stored_size || e.stored_size > p.stored_size - e.offset) continue;
        e.checksum = checksum(std::span(bytes).subspan(p.offset + e.offset, e.stored_size));
        store(bytes, d.offset + at, e);
      }
    }
  }
  for (std::uint64_t i = 0; i < h.toc_count; ++i) {
    auto& e = toc[i];
    if (inside(bytes, e.offset, e.stored_size))
      e.checksum = checksum(std::span(bytes).subspan(e.offset, e.stored_size));
    store(bytes, h.toc_offset + i * entry, e);
  }
  h.toc_checksum = checksum(std::span(bytes).subspan(h.toc_offset, h.toc_count * entry));
  store(bytes, 0, h);
  h.header_checksum = checksum(std::span(bytes).first(56));
  store(bytes, 0, h);
  return true;
}

void read_as_inspect_does(const std::vector<std::byte>& bytes) {
  const auto path = fuzz::write_input("input.vxp", bytes.data(), bytes.size());
  bool verified = false;
  fuzz::expect_only_vxp_errors("fuzz_package", [&] {
    const PackageReader reader(path);
    const auto summary = inspect_package(reader);
    (void)format_inspection(summary);
    verify_package(reader);
    verified = true;
  });
  // Verify stops at the first problem: where it found one, each section on its own too (where it found none, it
  // has read every section already).
  if (verified) return;
  fuzz::expect_only_vxp_errors("fuzz_package", [&] {
    const PackageReader reader(path);
    for (const auto& s : reader.sections()) {
      fuzz::expect_only_vxp_errors("fuzz_package", [&] {
        if (s.known && s.codec != pkg::Codec::draco) (void)reader.read(s);
      });
      if (s.known && s.kind == pkg::SectionKind::page_directory)
        fuzz::expect_only_vxp_errors("fuzz_package", [&] {
          const LookupPages lookup(reader, s.level);
          for (const auto& e : lookup.entries()) (void)lookup.read_page(e);
        });
      // The lod_points codec (occupancy code, delta byte planes) as the runtime decodes a level.
      if (s.known && s.kind == pkg::SectionKind::lod_points)
        fuzz::expect_only_vxp_errors("fuzz_package", [&] { (void)read_lod_points(reader, s.level); });
    }
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::byte> bytes(reinterpret_cast<const std::byte*>(data),
                               reinterpret_cast<const std::byte*>(data) + size);
  read_as_inspect_does(bytes);
  if (fix_checksums(bytes)) read_as_inspect_does(bytes);
  return 0;
}
