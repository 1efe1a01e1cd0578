#include "vxp/formats/lod_points_codec.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>

#include "vxp/formats/error.h"
#include "vxp/formats/occupancy_code.h"
#include "vxp/formats/package_reader.h"

namespace vxp {

namespace {

// Byte planes after the occupancy code, each point_count bytes (SPEC.md, "lod_points").
enum Plane : int {
  normal_x_lo,
  normal_x_hi,
  normal_y_lo,
  normal_y_hi,
  u_lo,
  u_hi,
  v_lo,
  v_hi,
  red,
  green,
  blue,
  alpha,
  material_lo,
  material_hi,
  plane_count
};

constexpr std::int32_t kSnorm16Max = 32767;

std::int32_t normal_max(unsigned bits) { return (1 << (bits - 1)) - 1; }

// snorm16 -> snorm of `bits` and back, both rounded to nearest: expanding then rounding again gives the
// same value back, so decoding and re-encoding a section is stable.
std::int32_t to_bits(std::uint16_t snorm16, unsigned bits) {
  const std::int32_t v = std::max<std::int32_t>(static_cast<std::int16_t>(snorm16), -kSnorm16Max);
  return static_cast<std::int32_t>(std::lround(double(v) * normal_max(bits) / kSnorm16Max));
}
std::uint16_t to_snorm16(std::int32_t q, unsigned bits) {
  return static_cast<std::uint16_t>(std::lround(double(q) * kSnorm16Max / normal_max(bits)));
}

// Deltas along Morton order, zigzagged so that small steps either way are small numbers.
std::uint16_t zigzag16(std::uint16_t delta) {
  const auto d = static_cast<std::int16_t>(delta);
  return static_cast<std::uint16_t>((static_cast<std::uint16_t>(d) << 1) ^ static_cast<std::uint16_t>(d >> 15));
}
std::uint16_t unzigzag16(std::uint16_t z) { return static_cast<std::uint16_t>((z >> 1) ^ (0u - (z & 1u))); }
std::uint8_t zigzag8(std::uint8_t delta) {
  const auto d = static_cast<std::int8_t>(delta);
  return static_cast<std::uint8_t>((static_cast<std::uint8_t>(d) << 1) ^ static_cast<std::uint8_t>(d >> 7));
}
std::uint8_t unzigzag8(std::uint8_t z) { return static_cast<std::uint8_t>((z >> 1) ^ (0u - (z & 1u))); }

// The running sums of one delta-coded field: set(i, value) for each point. One field at a time keeps the
// loops short and sequential over two planes (or one), which is several times faster than point by point.
template <class Set>
void undelta16(const std::byte* lo, const std::byte* hi, std::size_t n, Set set) {
  std::uint16_t value = 0;
  for (std::size_t i = 0; i < n; ++i) {
    value = static_cast<std::uint16_t>(value +
                                       unzigzag16(static_cast<std::uint16_t>(std::to_integer<unsigned>(lo[i]) |
                                                                             std::to_integer<unsigned>(hi[i]) << 8)));
    set(i, value);
  }
}
template <class Set>
void undelta8(const std::byte* plane, std::size_t n, Set set) {
  std::uint8_t value = 0;
  for (std::size_t i = 0; i < n; ++i) {
    value = static_cast<std::uint8_t>(value + unzigzag8(std::to_integer<std::uint8_t>(plane[i])));
    set(i, value);
  }
}

std::uint8_t byte_of(std::uint32_t word, int k) { return static_cast<std::uint8_t>(word >> (8 * k)); }

}  // namespace

double normal_max_error_degrees(unsigned normal_bits) {
  // The worst of 100,000 random and the six axis normals (lod_points_codec_test), rounded up: about
  // 60 degrees / 2^bits. 16 bits is the records' own precision (kOctahedralMaxErrorDegrees).
  switch (normal_bits) {
    case 8:
      return 1.0;
    case 9:
      return 0.5;
    case 10:
      return 0.25;
    case 11:
      return 0.125;
    case 12:
      return 0.065;
    case 13:
      return 0.035;
    case 14:
      return 0.02;
    case 15:
      return 0.012;
    default:
      return kOctahedralMaxErrorDegrees;
  }
}

namespace {

// snorm16 -> q at `bits` for every snorm16 (to_bits, tabulated once per bit count: the encoder's inner loop).
const std::int16_t* quantizer(unsigned bits) {
  if (bits < 2 || bits > 16) throw Error(ErrorKind::usage, "normal bits " + std::to_string(bits) + " outside 2..16");
  static std::once_flag once[17];
  static std::unique_ptr<std::int16_t[]> tables[17];
  std::call_once(once[bits], [bits] {
    tables[bits] = std::make_unique<std::int16_t[]>(65536);
    for (std::uint32_t s = 0; s < 65536; ++s)
      tables[bits][s] = static_cast<std::int16_t>(to_bits(static_cast<std::uint16_t>(s), bits));
  });
  return tables[bits].get();
}

}  // namespace

std::uint32_t normal_at_rest(std::uint32_t packed, unsigned normal_bits) {
  const std::int16_t* quantize = quantizer(normal_bits);
  return std::uint32_t(to_snorm16(quantize[packed & 0xffff], normal_bits)) |
         std::uint32_t(to_snorm16(quantize[packed >> 16], normal_bits)) << 16;
}

LodPointsEncoder::LodPointsEncoder(std::uint32_t level, unsigned normal_bits)
    : level_(level), normal_bits_(normal_bits), cells_(3 * std::min<std::uint32_t>(level, 16)) {
  if (normal_bits < kMinNormalBits || normal_bits > 16)
    throw Error(ErrorKind::usage,
                "normal bits " + std::to_string(normal_bits) + " outside " + std::to_string(kMinNormalBits) + "..16");
  if (level > 16) throw Error(ErrorKind::usage, "lod_points level " + std::to_string(level) + " is above 16");
}

void LodPointsEncoder::append(std::uint64_t code, const PointRecord& record) {
  append(std::span(&code, 1), std::span(&record, 1));
}

void LodPointsEncoder::append(std::span<const std::uint64_t> codes, std::span<const PointRecord> records) {
  if (codes.size() != records.size())
    throw Error(ErrorKind::usage, "lod_points: " + std::to_string(codes.size()) + " codes for " +
                                      std::to_string(records.size()) + " records");
  const std::size_t base = count(), n = records.size();
  const std::int16_t* quantize = quantizer(normal_bits_);
  std::uint8_t* plane[plane_count];
  for (int p = 0; p < plane_count; ++p) plane[p] = planes_[p].extend(n);
  for (std::size_t i = 0; i < n; ++i) {
    const PointRecord& r = records[i];
    const std::uint64_t code = codes[i];
    if (r.x >> level_ || r.y >> level_ || r.z >> level_ || (base + i > 0 && code <= previous_code_)) {
      for (auto& p : planes_) p.truncate(base + i);  // keep what was appended
      throw Error(ErrorKind::usage,
                  "lod_points[" + std::to_string(level_) + "]: point " + std::to_string(base + i) +
                      (r.x >> level_ || r.y >> level_ || r.z >> level_ ? " lies outside the level's grid"
                                                                       : " breaks Morton order"));
    }
    cells_.append(code);
    previous_code_ = code;
    auto put16 = [&](int p, std::uint16_t value, std::uint16_t previous) {
      const std::uint16_t z = zigzag16(static_cast<std::uint16_t>(value - previous));
      plane[p][i] = static_cast<std::uint8_t>(z & 0xff);
      plane[p + 1][i] = static_cast<std::uint8_t>(z >> 8);
    };
    const std::int32_t q[2] = {quantize[r.normal & 0xffff], quantize[r.normal >> 16]};
    for (int c = 0; c < 2; ++c)
      put16(normal_x_lo + 2 * c, static_cast<std::uint16_t>(q[c]), static_cast<std::uint16_t>(previous_q_[c]));
    put16(u_lo, r.uv & 0xffff, previous_.uv & 0xffff);
    put16(v_lo, r.uv >> 16, previous_.uv >> 16);
    for (int k = 0; k < 4; ++k)
      plane[red + k][i] = zigzag8(static_cast<std::uint8_t>(byte_of(r.srgba, k) - byte_of(previous_.srgba, k)));
    put16(material_lo, r.material, previous_.material);
    previous_ = r;
    previous_q_[0] = q[0];
    previous_q_[1] = q[1];
  }
}

std::uint64_t LodPointsEncoder::raw_size() const {
  return sizeof(LodPointsHeader) + cells_.size() + plane_count * count();
}

std::vector<std::span<const std::byte>> LodPointsEncoder::raw_pieces() {
  header_ = LodPointsHeader{level_, normal_bits_, count(), cells_.size(), 0};
  std::vector<std::span<const std::byte>> pieces;
  pieces.push_back(std::as_bytes(std::span(&header_, 1)));
  for (const auto& depth : cells_.depths()) pieces.push_back(std::as_bytes(depth.span()));
  for (const auto& plane : planes_) pieces.push_back(std::as_bytes(plane.span()));
  return pieces;
}

std::vector<std::byte> encode_lod_points(std::span<const PointRecord> records, std::uint32_t level,
                                         unsigned normal_bits) {
  LodPointsEncoder encoder(level, normal_bits);
  for (const PointRecord& r : records) encoder.append(r);
  std::vector<std::byte> raw;
  raw.reserve(encoder.raw_size());
  for (const auto piece : encoder.raw_pieces()) raw.insert(raw.end(), piece.begin(), piece.end());
  return raw;
}

LodPointsHeader lod_points_header(std::span<const std::byte> raw, const std::string& where) {
  LodPointsHeader header{};
  if (raw.size() < sizeof header)
    throw Error(ErrorKind::bad_input, where + ": " + std::to_string(raw.size()) + " bytes, shorter than the " +
                                          std::to_string(sizeof header) + "-byte header");
  std::memcpy(&header, raw.data(), sizeof header);
  if (header.reserved != 0) throw Error(ErrorKind::bad_input, where + ": reserved header field is not 0");
  if (header.normal_bits < kMinNormalBits || header.normal_bits > 16)
    throw Error(ErrorKind::bad_input, where + ": normal bits " + std::to_string(header.normal_bits) + " outside 8..16");
  return header;
}

std::vector<PointRecord> decode_lod_points(std::span<const std::byte> raw, std::uint64_t count, std::uint32_t level,
                                           const std::string& where) {
  const LodPointsHeader header = lod_points_header(raw, where);
  const auto fail = [&](const std::string& what) { throw Error(ErrorKind::bad_input, where + ": " + what); };
  if (header.level != level)
    fail("header says level " + std::to_string(header.level) + ", the TOC " + std::to_string(level));
  if (header.point_count != count)
    fail("header says " + std::to_string(header.point_count) + " points, the TOC " + std::to_string(count));
  // Sizes before anything is allocated: header + occupancy code + one byte per point and plane.
  const std::uint64_t body = raw.size() - sizeof header;
  if (header.cells_bytes > body || (body - header.cells_bytes) % plane_count != 0 ||
      (body - header.cells_bytes) / plane_count != count)
    fail(std::to_string(raw.size()) + " bytes are not a header, a " + std::to_string(header.cells_bytes) +
         "-byte occupancy code and " + std::to_string(plane_count) + " planes of " + std::to_string(count) + " bytes");
  const auto* cells_begin = reinterpret_cast<const std::uint8_t*>(raw.data() + sizeof header);
  const auto codes = decode_occupancy({cells_begin, static_cast<std::size_t>(header.cells_bytes)}, 3 * level, count,
                                      where + ": cells");
  const std::size_t n = codes.size();
  const std::byte* planes = raw.data() + sizeof header + header.cells_bytes;
  const auto plane = [&](int p) { return planes + std::size_t(p) * n; };
  const std::int32_t limit = normal_max(header.normal_bits);
  // q -> snorm16 for every q in [-limit, limit]: a table instead of rounding per point, where the level has more
  // normal components than the table entries (at 16 bits the table is 65,535 roundings: a small level, or a
  // fuzzer's input, is decoded faster without it).
  std::vector<std::uint16_t> expand;
  if (2 * n > 2 * std::size_t(limit) + 1) {
    expand.resize(2 * std::size_t(limit) + 1);
    for (std::int32_t q = -limit; q <= limit; ++q) expand[q + limit] = to_snorm16(q, header.normal_bits);
  }
  const auto snorm16_of = [&](std::int32_t q) {
    return expand.empty() ? to_snorm16(q, header.normal_bits) : expand[q + limit];
  };

  std::vector<PointRecord> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::u32vec3 cell = morton_decode(codes[i]);
    out[i].x = static_cast<std::uint16_t>(cell.x);
    out[i].y = static_cast<std::uint16_t>(cell.y);
    out[i].z = static_cast<std::uint16_t>(cell.z);
  }
  for (int c = 0; c < 2; ++c)
    undelta16(plane(normal_x_lo + 2 * c), plane(normal_x_hi + 2 * c), n, [&](std::size_t i, std::uint16_t v) {
      const std::int32_t q = static_cast<std::int16_t>(v);
      if (q < -limit || q > limit)
        fail("point " + std::to_string(i) + ": normal component " + std::to_string(q) + " outside +-" +
             std::to_string(limit));
      out[i].normal |= std::uint32_t(snorm16_of(q)) << (16 * c);
    });
  for (int c = 0; c < 2; ++c)
    undelta16(plane(u_lo + 2 * c), plane(u_hi + 2 * c), n,
              [&](std::size_t i, std::uint16_t v) { out[i].uv |= std::uint32_t(v) << (16 * c); });
  for (int k = 0; k < 4; ++k)
    undelta8(plane(red + k), n, [&](std::size_t i, std::uint8_t v) { out[i].srgba |= std::uint32_t(v) << (8 * k); });
  undelta16(plane(material_lo), plane(material_hi), n, [&](std::size_t i, std::uint16_t v) { out[i].material = v; });
  return out;
}

std::vector<PointRecord> read_lod_points(const PackageReader& reader, std::uint32_t level) {
  const SectionInfo* section = reader.find(pkg::SectionKind::lod_points, level);
  if (!section)
    throw_bad_input(reader.path(), "lod_points[" + std::to_string(level) + "]", "the package has no such level");
  return decode_lod_points(reader.read(*section), section->item_count, level, reader.where(*section));
}

}  // namespace vxp
