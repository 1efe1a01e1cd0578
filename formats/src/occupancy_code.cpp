#include "vxp/formats/occupancy_code.h"

#include <bit>

#include "vxp/formats/error.h"

namespace vxp {

namespace {

// The tree has one mask level per 3 bits of code; the top one takes what is left over (1, 2 or 3 bits).
unsigned depth_of(unsigned bits) { return (bits + 2) / 3; }
unsigned top_bits(unsigned bits) { return bits - 3 * (depth_of(bits) - 1); }

}  // namespace

std::vector<std::uint8_t> encode_occupancy(std::span<const std::uint64_t> codes, unsigned bits) {
  if (bits > 63) throw Error(ErrorKind::usage, "occupancy code of " + std::to_string(bits) + "-bit cells");
  for (std::size_t i = 0; i < codes.size(); ++i) {
    if (codes[i] >> bits != 0)
      throw Error(ErrorKind::usage,
                  "occupancy code: cell " + std::to_string(codes[i]) + " is not below 2^" + std::to_string(bits));
    if (i > 0 && codes[i] <= codes[i - 1])
      throw Error(ErrorKind::usage, "occupancy code: cells are not strictly increasing at " + std::to_string(i));
  }
  std::vector<std::uint8_t> out;
  if (codes.empty() || bits == 0) return out;
  // Level by level from the top: at each depth the nodes are the distinct prefixes of the codes, in
  // increasing order (the codes are sorted), and each node's mask holds the next 3-bit digit of its children.
  const unsigned depth = depth_of(bits);
  for (unsigned d = 0; d < depth; ++d) {
    const unsigned width = d == 0 ? top_bits(bits) : 3;
    const unsigned below = bits - (top_bits(bits) + 3 * d);  // bits below this depth's digit
    std::uint64_t node = ~0ull;                              // no prefix: codes are below 2^63
    for (const std::uint64_t code : codes) {
      const std::uint64_t parent = code >> (below + width);
      const unsigned digit = static_cast<unsigned>(code >> below) & 7u;
      if (parent != node) {
        out.push_back(0);
        node = parent;
      }
      out.back() |= static_cast<std::uint8_t>(1u << digit);
    }
  }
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
