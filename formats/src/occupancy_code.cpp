#include "vxp/formats/occupancy_code.h"

#include <bit>

#include "vxp/formats/error.h"

namespace vxp {

namespace {

// The tree has one mask level per 3 bits of code; the top one takes what is left over (1, 2 or 3 bits).
unsigned depth_of(unsigned bits) { return (bits + 2) / 3; }
unsigned top_bits(unsigned bits) { return bits - 3 * (depth_of(bits) - 1); }

}  // namespace

OccupancyEncoder::OccupancyEncoder(unsigned bits) : bits_(bits) {
  if (bits > 63) throw Error(ErrorKind::usage, "occupancy code of " + std::to_string(bits) + "-bit cells");
  top_ = bits == 0 ? 0 : top_bits(bits);
  masks_.resize(bits == 0 ? 0 : depth_of(bits));
}

void OccupancyEncoder::append(std::uint64_t code) {
  if (code >> bits_ != 0)
    throw Error(ErrorKind::usage,
                "occupancy code: cell " + std::to_string(code) + " is not below 2^" + std::to_string(bits_));
  if (count_ > 0 && code <= last_)
    throw Error(ErrorKind::usage, "occupancy code: cells are not strictly increasing at " + std::to_string(count_));
  // From the deepest depth up: a new prefix at depth d starts a mask there; the first depth whose prefix is
  // unchanged only gains a bit, and every depth above it is unchanged too.
  const std::uint64_t previous = last_;
  const bool first = count_ == 0;
  last_ = code;
  ++count_;
  for (std::size_t d = masks_.size(); d-- > 0;) {
    const unsigned below = static_cast<unsigned>(3 * (masks_.size() - 1 - d));
    const unsigned width = d == 0 ? top_ : 3;
    const unsigned digit = static_cast<unsigned>(code >> below) & 7u;
    if (!first && (code >> (below + width)) == (previous >> (below + width))) {
      masks_[d].back() |= static_cast<std::uint8_t>(1u << digit);
      return;
    }
    masks_[d].push_back(static_cast<std::uint8_t>(1u << digit));
  }
}

std::uint64_t OccupancyEncoder::size() const {
  std::uint64_t n = 0;
  for (const auto& m : masks_) n += m.size();
  return n;
}

void OccupancyEncoder::write_to(std::vector<std::uint8_t>& out) const {
  // No reserve: callers append many small codes to one buffer, which must keep growing geometrically.
  for (const auto& m : masks_) out.insert(out.end(), m.data(), m.data() + m.size());
}

void OccupancyEncoder::clear() {
  for (auto& m : masks_) m.truncate(0);
  count_ = 0;
  last_ = 0;
}

std::vector<std::uint8_t> encode_occupancy(std::span<const std::uint64_t> codes, unsigned bits) {
  OccupancyEncoder encoder(bits);
  for (const std::uint64_t code : codes) encoder.append(code);
  std::vector<std::uint8_t> out;
  encoder.write_to(out);
  return out;
}

std::vector<std::uint64_t> decode_occupancy(std::span<const std::uint8_t> bytes, unsigned bits, std::uint64_t expected,
                                            const std::string& where) {
  const auto fail = [&](const std::string& what) { throw Error(ErrorKind::bad_input, where + ": occupancy " + what); };
  if (bits > 63) fail("of " + std::to_string(bits) + "-bit cells");
  if (expected == 0) {
    if (!bytes.empty()) fail("of no cells must have no bytes");
    return {};
  }
  if (bits == 0) {
    if (!bytes.empty() || expected != 1) fail("of a single cell must hold one cell and have no bytes");
    return {0};
  }
  // No more cells than the code can name and than the caller expects: bounds the output before allocating.
  if (expected > (1ull << bits)) fail("cannot hold " + std::to_string(expected) + " cells");
  std::vector<std::uint64_t> nodes = {0}, next;
  std::size_t at = 0;
  const unsigned depth = depth_of(bits);
  for (unsigned d = 0; d < depth; ++d) {
    if (nodes.size() > bytes.size() - at)
      fail("code ends early: depth " + std::to_string(d) + " needs " + std::to_string(nodes.size()) + " masks, " +
           std::to_string(bytes.size() - at) + " bytes are left");
    const unsigned width = d == 0 ? top_bits(bits) : 3;
    std::uint64_t children = 0;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const unsigned mask = bytes[at + i];
      if (mask == 0) fail("mask " + std::to_string(at + i) + " is zero (a node without cells)");
      if (mask >> (1u << width) != 0) fail("top mask names cells outside the code's range");
      children += static_cast<unsigned>(std::popcount(mask));
    }
    if (children > expected)
      fail("holds at least " + std::to_string(children) + " cells, expected " + std::to_string(expected));
    next.clear();
    next.reserve(children);
    for (std::size_t i = 0; i < nodes.size(); ++i)
      for (unsigned c = 0, mask = bytes[at + i]; c < 8; ++c)
        if (mask >> c & 1) next.push_back(nodes[i] << width | c);
    at += nodes.size();
    nodes.swap(next);
  }
  if (at != bytes.size()) fail(std::to_string(bytes.size() - at) + " bytes left over after the code");
  if (nodes.size() != expected)
    fail("holds " + std::to_string(nodes.size()) + " cells, expected " + std::to_string(expected));
  return nodes;
}

}  // namespace vxp
