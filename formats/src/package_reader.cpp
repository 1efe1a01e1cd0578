#include "vxp/formats/package_reader.h"

#include <algorithm>
#include <cstring>

#include "vxp/formats/codec.h"
#include "vxp/formats/error.h"

namespace vxp {

namespace {

template <typename T>
T load(std::span<const std::byte> bytes, std::uint64_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

std::string hex(std::uint64_t v) {
  char buf[19];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace

PackageReader::PackageReader(const std::filesystem::path& path) : file_(path) { parse_header_and_toc(); }

void PackageReader::parse_header_and_toc() {
  const auto bytes = file_.bytes();
  const auto& path = file_.path();
  if (bytes.size() < pkg::kHeaderSize) {
    if (bytes.size() >= 4 && std::memcmp(bytes.data(), pkg::kMagic.data(), 4) != 0)
      throw_bad_input(path, "header", "not a vxp package (wrong magic)");
    throw_bad_input(path, "header",
                    "file is " + std::to_string(bytes.size()) + " bytes, shorter than the 64-byte header (truncated?)");
  }
  const auto header = load<pkg::Header>(bytes, 0);
  if (header.magic != pkg::kMagic) throw_bad_input(path, "header", "not a vxp package (wrong magic)");
  // The version is checked before the checksum: a newer major version may lay the header out differently.
  if (header.major != pkg::kFormatMajor)
    throw_bad_input(
        path, "header",
        "package format " + std::to_string(header.major) + "." + std::to_string(header.minor) +
            "; this vxp reads format " + std::to_string(pkg::kFormatMajor) + ".x" +
            (header.major > pkg::kFormatMajor ? " (a newer vxp wrote it)"
                                              : " (an older vxp wrote it; convert the mesh again with this vxp)"));
  if (checksum(bytes.first(56)) != header.header_checksum)
    throw_bad_input(path, "header", "header checksum mismatch (corrupted)");
  if (header.file_size != bytes.size())
    throw_bad_input(path, "header",
                    "header says the file is " + std::to_string(header.file_size) + " bytes but it is " +
                        std::to_string(bytes.size()) + (bytes.size() < header.file_size ? " (truncated)" : ""));
  major_ = header.major;
  minor_ = header.minor;

  // The TOC: an entry may grow in a later minor version; this reader reads the first 64 bytes of each.
  if (header.toc_entry_size < pkg::kTocEntrySize || header.toc_entry_size % 8 != 0)
    throw_bad_input(
        path, "table of contents",
        "entry size " + std::to_string(header.toc_entry_size) + ", expected a multiple of 8 of at least 64");
  if (header.toc_offset % pkg::kSectionAlignment != 0 || header.toc_offset < pkg::kHeaderSize ||
      header.toc_offset > bytes.size())
    throw_bad_input(
        path, "table of contents",
        "offset " + std::to_string(header.toc_offset) + " is not a 64-byte aligned position inside the file");
  const std::uint64_t room = bytes.size() - header.toc_offset;
  if (header.toc_count > room / header.toc_entry_size)
    throw_bad_input(path, "table of contents",
                    std::to_string(header.toc_count) + " entries do not fit in the " + std::to_string(room) +
                        " bytes after its offset");
  const std::uint64_t toc_bytes = header.toc_count * header.toc_entry_size;
  if (header.toc_offset + toc_bytes != bytes.size())
    throw_bad_input(
        path, "table of contents",
        std::to_string(bytes.size() - header.toc_offset - toc_bytes) + " bytes follow it; the TOC ends the file");
  if (header.reserved != 0) throw_bad_input(path, "header", "reserved field is not 0");
  if (checksum(bytes.subspan(header.toc_offset, toc_bytes)) != header.toc_checksum)
    throw_bad_input(path, "table of contents", "checksum mismatch (corrupted)");

  sections_.reserve(header.toc_count);
  for (std::uint64_t i = 0; i < header.toc_count; ++i) {
    const auto e = load<pkg::TocEntry>(bytes, header.toc_offset + i * header.toc_entry_size);
    const std::string where =
        "table of contents entry " + std::to_string(i) + " (" + pkg::section_label(e.kind, e.level) + ")";
    const bool known = pkg::is_known_kind(e.kind);
    if (!known && (e.flags & pkg::kSectionRequired))
      throw_bad_input(path, where, "required section of a kind this vxp does not know (written by a newer vxp?)");
    if (e.offset % pkg::kSectionAlignment != 0)
      throw_bad_input(path, where, "offset " + std::to_string(e.offset) + " is not 64-byte aligned");
    if (e.offset < pkg::kHeaderSize || e.offset > header.toc_offset || e.stored_size > header.toc_offset - e.offset)
      throw_bad_input(path, where,
                      "bytes " + std::to_string(e.offset) + "+" + std::to_string(e.stored_size) +
                          " lie outside the section area (64.." + std::to_string(header.toc_offset) + ")");
    if (e.reserved != 0) throw_bad_input(path, where, "reserved field is not 0");
    if (known) {
      const auto kind = static_cast<pkg::SectionKind>(e.kind);
      const auto codec = static_cast<pkg::Codec>(e.codec);
      if (pkg::codec_name(codec).empty()) throw_bad_input(path, where, "unknown codec " + std::to_string(e.codec));
      if (!pkg::codec_allowed(kind, codec))
        throw_bad_input(path, where, "codec " + std::string(pkg::codec_name(codec)) + " is not allowed for this kind");
      const bool per_level = pkg::is_per_level(kind);
      const std::uint32_t max_level = kind == pkg::SectionKind::textures ? pkg::kMaxTextures - 1 : pkg::kMaxLevel;
      if (per_level && e.level > max_level)
        throw_bad_input(path, where,
                        "level " + std::to_string(e.level) + " is outside 0.." + std::to_string(max_level));
      if (!per_level && e.level != pkg::kNoLevel)
        throw_bad_input(path, where, "a section of the whole object carries level " + std::to_string(e.level));
      if (codec == pkg::Codec::none && e.raw_size != e.stored_size)
        throw_bad_input(path, where, "stored without a codec but raw and stored sizes differ");
    }
    sections_.push_back(SectionInfo{static_cast<pkg::SectionKind>(e.kind), e.level, e.offset, e.stored_size, e.raw_size,
                                    static_cast<pkg::Codec>(e.codec), e.flags, e.checksum, e.item_count, known});
  }

  // Sections may not overlap each other (a TOC that aliases bytes is corrupt or hostile), nor repeat.
  std::vector<const SectionInfo*> by_offset;
  for (const auto& s : sections_) by_offset.push_back(&s);
  std::sort(by_offset.begin(), by_offset.end(), [](auto* a, auto* b) { return a->offset < b->offset; });
  for (std::size_t i = 1; i < by_offset.size(); ++i) {
    const auto* prev = by_offset[i - 1];
    if (prev->offset + prev->stored_size > by_offset[i]->offset)
      throw_bad_input(path, "table of contents", prev->label() + " and " + by_offset[i]->label() + " overlap");
  }
  auto key = [](const SectionInfo* s) { return std::pair(static_cast<std::uint32_t>(s->kind), s->level); };
  std::sort(by_offset.begin(), by_offset.end(), [&](auto* a, auto* b) { return key(a) < key(b); });
  for (std::size_t i = 1; i < by_offset.size(); ++i)
    if (by_offset[i]->known && key(by_offset[i - 1]) == key(by_offset[i]))
      throw_bad_input(path, "table of contents", by_offset[i]->label() + " appears twice");
}

const SectionInfo* PackageReader::find(pkg::SectionKind kind, std::uint32_t level) const {
  for (const auto& s : sections_)
    if (s.known && s.kind == kind && s.level == level) return &s;
  return nullptr;
}

std::vector<std::uint32_t> PackageReader::levels(pkg::SectionKind kind) const {
  std::vector<std::uint32_t> out;
  for (const auto& s : sections_)
    if (s.known && s.kind == kind) out.push_back(s.level);
  std::sort(out.begin(), out.end());
  return out;
}

std::span<const std::byte> PackageReader::stored(const SectionInfo& section) const {
  auto bytes = file_.bytes().subspan(section.offset, section.stored_size);
  const std::uint64_t actual = checksum(bytes);
  if (actual != section.checksum)
    throw_bad_input(
        path(), section.label(),
        "checksum mismatch (stored " + hex(section.checksum) + ", computed " + hex(actual) + "): corrupted");
  return bytes;
}

std::vector<std::byte> PackageReader::read(const SectionInfo& section) const {
  return decode(section.codec, stored(section), section.raw_size, where(section));
}

std::span<const std::byte> PackageReader::stored_range(const SectionInfo& section, std::uint64_t offset,
                                                       std::uint64_t size) const {
  if (offset > section.stored_size || size > section.stored_size - offset)
    throw_bad_input(path(), section.label(),
                    "bytes " + std::to_string(offset) + "+" + std::to_string(size) + " lie outside the section's " +
                        std::to_string(section.stored_size) + " bytes");
  return file_.bytes().subspan(section.offset + offset, size);
}

std::string PackageReader::where(const SectionInfo& section) const { return path().string() + ": " + section.label(); }

}  // namespace vxp
