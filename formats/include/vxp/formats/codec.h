// Section codecs and the checksum every stored byte range carries.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "vxp/formats/package_layout.h"

namespace vxp {

// XXH3-64 with seed 0 of `bytes`: the checksum of every section and every lookup page.
std::uint64_t checksum(std::span<const std::byte> bytes);

// zstd level used when a stage does not name one: level 9 compresses lookup pages within a few percent of
// level 19 at a tenth of the time.
inline constexpr int kDefaultZstdLevel = 9;

// Encodes `raw` with `codec` (none or zstd; draco is a geometry codec and has its own encoder).
// Throws vxp::Error (usage) for a codec that cannot encode arbitrary bytes.
std::vector<std::byte> encode(pkg::Codec codec, std::span<const std::byte> raw, int zstd_level = kDefaultZstdLevel);

// Decodes `stored` into exactly `raw_size` bytes. `what` names the file and section for messages.
// Throws vxp::Error (bad_input) when the bytes do not decode to exactly raw_size bytes, and refuses
// a raw_size larger than the codec can produce from stored.size() bytes (a decompression bomb).
std::vector<std::byte> decode(pkg::Codec codec, std::span<const std::byte> stored, std::uint64_t raw_size,
                              const std::string& what);

}  // namespace vxp
