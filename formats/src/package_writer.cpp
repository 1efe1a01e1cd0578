#include "vxp/formats/package_writer.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "vxp/formats/error.h"

namespace vxp {

namespace {

std::span<const std::byte> as_bytes_of(const auto& value) { return std::as_bytes(std::span(&value, 1)); }

[[noreturn]] void throw_io(const std::filesystem::path& path, const char* what, int err) {
  throw_environment(path, std::string(what) + ": " + std::strerror(err));
}

}  // namespace

PackageWriter::PackageWriter(std::filesystem::path target) : target_(std::move(target)) {
  std::filesystem::path folder = target_.parent_path();
  if (folder.empty()) folder = ".";
  // The temporary file lives beside the target so that rename() is atomic (same file system).
  std::string name = target_.filename().string();
  name.insert(name.begin(), '.');
  name += ".tmp-XXXXXX";
  std::string pattern = (folder / name).string();
  fd_ = ::mkostemp(pattern.data(), O_CLOEXEC);
  if (fd_ < 0) throw_io(target_, "cannot create a temporary file in its folder", errno);
  temp_ = pattern;
  try {
    // mkostemp makes the file private (0600); a package gets the permissions any new file would.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    if (::fchmod(fd_, 0666 & ~mask) != 0) throw_io(target_, "cannot set the permissions of the temporary file", errno);
    // The header is written last, once the TOC is known; reserve its bytes now.
    const std::byte zeros[pkg::kHeaderSize] = {};
    write_at_end(zeros);
  } catch (...) {
    ::close(fd_);
    ::unlink(temp_.c_str());
    throw;
  }
}

PackageWriter::~PackageWriter() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
}

void PackageWriter::write_at_end(std::span<const std::byte> bytes) {
  const std::byte* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    ssize_t n = ::pwrite(fd_, p, left, static_cast<off_t>(position_));
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_io(target_, "cannot write the package", errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
    position_ += static_cast<std::uint64_t>(n);
  }
}

void PackageWriter::pad_to_alignment() {
  static const std::byte zeros[pkg::kSectionAlignment] = {};
  std::uint64_t aligned = pkg::align_up(position_, pkg::kSectionAlignment);
  write_at_end(std::span(zeros, aligned - position_));
}

void PackageWriter::check_unique(std::uint32_t kind, std::uint32_t level) const {
  // Unknown optional kinds may repeat (a newer writer's business); they are carried through as they are.
  if (!pkg::is_known_kind(kind)) return;
  for (const auto& e : toc_)
    if (e.kind == kind && e.level == level)
      throw Error(ErrorKind::usage, target_.string() + ": " + pkg::section_label(kind, level) + " added twice");
}

void PackageWriter::add(pkg::SectionKind kind, std::uint32_t level, std::span<const std::byte> raw,
                        const SectionOptions& options) {
  std::vector<std::byte> stored = encode(options.codec, raw, options.zstd_level);
  SectionInfo entry{kind, level, 0, 0, raw.size(), options.codec, options.flags, 0, options.item_count, true};
  add_encoded(entry, stored);
}

void PackageWriter::add_encoded(const SectionInfo& entry, std::span<const std::byte> stored) {
  const auto kind = static_cast<std::uint32_t>(entry.kind);
  check_unique(kind, entry.level);
  // Refuse here what every reader would refuse: a package this writer makes always opens.
  if (pkg::is_known_kind(kind)) {
    const auto label = target_.string() + ": " + pkg::section_label(kind, entry.level);
    if (!pkg::codec_allowed(entry.kind, entry.codec))
      throw Error(ErrorKind::usage, label + ": codec " + std::string(pkg::codec_name(entry.codec)) + " is not allowed");
    const std::uint32_t max_level = entry.kind == pkg::SectionKind::textures ? pkg::kMaxTextures - 1 : pkg::kMaxLevel;
    if (pkg::is_per_level(entry.kind) ? entry.level > max_level : entry.level != pkg::kNoLevel)
      throw Error(ErrorKind::usage, label + ": level out of range for this kind");
  }
  pad_to_alignment();
  pkg::TocEntry e{kind,
                  entry.level,
                  position_,
                  stored.size(),
                  entry.raw_size,
                  static_cast<std::uint32_t>(entry.codec),
                  entry.flags,
                  checksum(stored),
                  entry.item_count,
                  0};
  write_at_end(stored);
  toc_.push_back(e);
}

void PackageWriter::copy_from(const PackageReader& source, const std::function<bool(const SectionInfo&)>& keep) {
  for (const auto& s : source.sections())
    if (keep(s)) add_encoded(s, source.stored(s));
}

void PackageWriter::commit() {
  if (committed_) throw Error(ErrorKind::usage, target_.string() + ": package committed twice");
  pad_to_alignment();
  pkg::Header header{};
  header.magic = pkg::kMagic;
  header.major = pkg::kFormatMajor;
  header.minor = pkg::kFormatMinor;
  header.toc_offset = position_;
  header.toc_count = toc_.size();
  header.toc_entry_size = pkg::kTocEntrySize;
  auto toc_bytes = std::as_bytes(std::span(toc_));
  header.toc_checksum = checksum(toc_bytes);
  write_at_end(toc_bytes);
  header.file_size = position_;
  header.header_checksum = checksum(as_bytes_of(header).first(56));

  const std::uint64_t end = position_;
  position_ = 0;
  write_at_end(as_bytes_of(header));
  position_ = end;

  if (::fsync(fd_) != 0) throw_io(target_, "cannot flush the package to disk", errno);
  if (::close(fd_) != 0) {
    fd_ = -1;
    throw_io(target_, "cannot close the package", errno);
  }
  fd_ = -1;
  if (::rename(temp_.c_str(), target_.c_str()) != 0) throw_io(target_, "cannot move the package into place", errno);
  committed_ = true;
  // Make the rename itself durable: a crash right after commit() must not bring back the old package.
  std::filesystem::path folder = target_.parent_path();
  if (folder.empty()) folder = ".";
  int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

}  // namespace vxp
