#include "vxp/formats/codec.h"

#include <xxhash.h>
#include <zstd.h>

#include <string>

#include "vxp/formats/error.h"

namespace vxp {

std::uint64_t checksum(std::span<const std::byte> bytes) { return XXH3_64bits(bytes.data(), bytes.size()); }

std::vector<std::byte> encode(pkg::Codec codec, std::span<const std::byte> raw, int zstd_level) {
  switch (codec) {
    case pkg::Codec::none:
      return {raw.begin(), raw.end()};
    case pkg::Codec::zstd: {
      std::vector<std::byte> out(ZSTD_compressBound(raw.size()));
      std::size_t n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), zstd_level);
      if (ZSTD_isError(n)) throw Error(ErrorKind::environment, std::string("zstd: ") + ZSTD_getErrorName(n));
      out.resize(n);
      return out;
    }
    case pkg::Codec::draco:
      break;
  }
  throw Error(ErrorKind::usage, "codec '" + std::string(pkg::codec_name(codec)) +
                                    "' encodes geometry only; use none or zstd for this section");
}

std::vector<std::byte> decode(pkg::Codec codec, std::span<const std::byte> stored, std::uint64_t raw_size,
                              const std::string& what) {
  switch (codec) {
    case pkg::Codec::none:
      if (stored.size() != raw_size)
        throw Error(ErrorKind::bad_input, what + ": stored " + std::to_string(stored.size()) +
                                              " bytes without a codec but raw size says " + std::to_string(raw_size));
      return {stored.begin(), stored.end()};
    case pkg::Codec::zstd: {
      if (raw_size > (stored.size() + 1) * pkg::kMaxZstdRatio)
        throw Error(ErrorKind::bad_input, what + ": raw size " + std::to_string(raw_size) + " is more than zstd can " +
                                              "produce from " + std::to_string(stored.size()) + " bytes");
      unsigned long long frame = ZSTD_getFrameContentSize(stored.data(), stored.size());
      if (frame == ZSTD_CONTENTSIZE_ERROR)
        throw Error(ErrorKind::bad_input, what + ": not a zstd frame");
      if (frame != ZSTD_CONTENTSIZE_UNKNOWN && frame != raw_size)
        throw Error(ErrorKind::bad_input, what + ": zstd frame holds " + std::to_string(frame) +
                                              " bytes but raw size says " + std::to_string(raw_size));
      std::vector<std::byte> out(raw_size);
      std::size_t n = ZSTD_decompress(out.data(), out.size(), stored.data(), stored.size());
      if (ZSTD_isError(n)) throw Error(ErrorKind::bad_input, what + ": zstd: " + ZSTD_getErrorName(n));
      if (n != raw_size)
        throw Error(ErrorKind::bad_input, what + ": decoded " + std::to_string(n) + " bytes, expected " +
                                              std::to_string(raw_size));
      return out;
    }
    case pkg::Codec::draco:
      throw Error(ErrorKind::bad_input, what + ": draco-coded section; read it with its kind's decoder");
  }
  throw Error(ErrorKind::bad_input, what + ": unknown codec " + std::to_string(static_cast<std::uint32_t>(codec)));
}

}  // namespace vxp
