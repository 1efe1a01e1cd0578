#include "vxp/formats/codec.h"

#include <xxhash.h>
#include <zstd.h>

#include <algorithm>
#include <memory>
#include <string>

#include "vxp/formats/error.h"

namespace vxp {

namespace {

// Streams the frame into a buffer that grows with the output actually produced (doubling, from 1 MiB),
// so a damaged frame that claims a huge size fails before the memory is taken.
std::vector<std::byte> decompress_growing(std::span<const std::byte> stored, std::uint64_t raw_size,
                                          const std::string& what) {
  // One decompression context per thread, reset for each frame: a context is about 160 KiB, and making one per
  // section cost more than decoding a small section (most of a fuzzer's time per input, issue 25).
  thread_local const std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> context(ZSTD_createDCtx(), ZSTD_freeDCtx);
  if (!context) throw Error(ErrorKind::environment, what + ": zstd: out of memory");
  ZSTD_DCtx_reset(context.get(), ZSTD_reset_session_only);
  std::vector<std::byte> out(std::min<std::uint64_t>(raw_size, 1u << 20));
  ZSTD_inBuffer in{stored.data(), stored.size(), 0};
  std::size_t produced = 0;
  for (;;) {
    ZSTD_outBuffer o{out.data() + produced, out.size() - produced, 0};
    const std::size_t r = ZSTD_decompressStream(context.get(), &o, &in);
    if (ZSTD_isError(r)) throw Error(ErrorKind::bad_input, what + ": zstd: " + ZSTD_getErrorName(r));
    produced += o.pos;
    if (r == 0) break;  // frame complete
    if (produced == out.size()) {
      if (out.size() == raw_size)
        throw Error(ErrorKind::bad_input,
                    what + ": zstd frame holds more than its raw size " + std::to_string(raw_size));
      out.resize(std::min<std::uint64_t>(raw_size, std::uint64_t(out.size()) * 2));
    } else if (in.pos == in.size && o.pos == 0) {
      throw Error(ErrorKind::bad_input, what + ": zstd frame is truncated");
    }
  }
  if (produced != raw_size)
    throw Error(ErrorKind::bad_input,
                what + ": decoded " + std::to_string(produced) + " bytes, expected " + std::to_string(raw_size));
  return out;
}

}  // namespace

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
      // Exactly one frame, which declares its content size (our writer always does) and declares raw_size.
      const std::size_t frame_bytes = ZSTD_findFrameCompressedSize(stored.data(), stored.size());
      if (ZSTD_isError(frame_bytes)) throw Error(ErrorKind::bad_input, what + ": not a zstd frame");
      if (frame_bytes != stored.size())
        throw Error(ErrorKind::bad_input,
                    what + ": " + std::to_string(stored.size() - frame_bytes) + " bytes follow the zstd frame");
      const unsigned long long frame = ZSTD_getFrameContentSize(stored.data(), stored.size());
      if (frame != raw_size)
        throw Error(ErrorKind::bad_input,
                    what + ": zstd frame declares " +
                        (frame == ZSTD_CONTENTSIZE_UNKNOWN ? "no content size" : std::to_string(frame) + " bytes") +
                        " but raw size says " + std::to_string(raw_size));
      return decompress_growing(stored, raw_size, what);
    }
    case pkg::Codec::draco:
      throw Error(ErrorKind::bad_input, what + ": draco-coded section; read it with its kind's decoder");
  }
  throw Error(ErrorKind::bad_input, what + ": unknown codec " + std::to_string(static_cast<std::uint32_t>(codec)));
}

}  // namespace vxp
