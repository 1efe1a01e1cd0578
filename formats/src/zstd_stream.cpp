#include "vxp/formats/zstd_stream.h"

#include <zstd.h>

#include <memory>
#include <string>

#include "vxp/formats/error.h"

namespace vxp {

namespace {

void check(std::size_t result) {
  if (ZSTD_isError(result)) throw Error(ErrorKind::environment, std::string("zstd: ") + ZSTD_getErrorName(result));
}

}  // namespace

std::vector<std::byte> zstd_compress_pieces(std::span<const std::span<const std::byte>> pieces, int level,
                                            int workers) {
  std::unique_ptr<ZSTD_CCtx, decltype(&ZSTD_freeCCtx)> context(ZSTD_createCCtx(), ZSTD_freeCCtx);
  if (!context) throw Error(ErrorKind::environment, "zstd: out of memory");
  std::size_t total = 0;
  for (const auto& piece : pieces) total += piece.size();
  check(ZSTD_CCtx_setParameter(context.get(), ZSTD_c_compressionLevel, level));
  check(ZSTD_CCtx_setParameter(context.get(), ZSTD_c_contentSizeFlag, 1));
  if (workers > 0) check(ZSTD_CCtx_setParameter(context.get(), ZSTD_c_nbWorkers, workers));
  check(ZSTD_CCtx_setPledgedSrcSize(context.get(), total));
  std::vector<std::byte> out;
  // Reserved, not filled: the pages of the bound that the frame does not use are never touched.
  out.reserve(ZSTD_compressBound(total));
  std::vector<std::byte> buffer(ZSTD_CStreamOutSize());
  auto drain = [&](ZSTD_inBuffer& in, ZSTD_EndDirective mode) {
    for (;;) {
      ZSTD_outBuffer o{buffer.data(), buffer.size(), 0};
      const std::size_t left = ZSTD_compressStream2(context.get(), &o, &in, mode);
      check(left);
      out.insert(out.end(), buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(o.pos));
      if (mode == ZSTD_e_end ? left == 0 : in.pos == in.size) return;
    }
  };
  // At least one ZSTD_e_continue call before the end: zstd's one-shot path (a first call with ZSTD_e_end)
  // splits multi-threaded jobs by the number of workers (zstd issue 2327).
  for (const auto& piece : pieces) {
    ZSTD_inBuffer in{piece.data(), piece.size(), 0};
    drain(in, ZSTD_e_continue);
  }
  ZSTD_inBuffer none{nullptr, 0, 0};
  drain(none, ZSTD_e_end);
  return out;
}

ZstdContext::ZstdContext() : context_(ZSTD_createCCtx()) {
  if (!context_) throw Error(ErrorKind::environment, "zstd: out of memory");
}

ZstdContext::~ZstdContext() { ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(context_)); }

std::vector<std::byte> ZstdContext::compress(std::span<const std::byte> raw, int level) {
  std::vector<std::byte> out(ZSTD_compressBound(raw.size()));
  const std::size_t n =
      ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(context_), out.data(), out.size(), raw.data(), raw.size(), level);
  check(n);
  out.resize(n);
  return out;
}

}  // namespace vxp
