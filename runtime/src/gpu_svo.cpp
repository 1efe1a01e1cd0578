#include "vxp/runtime/gpu_svo.h"

#include <epoxy/gl.h>

#include <bit>
#include <string>

#include "gpu_contracts.h"
#include "vxp/formats/error.h"
#include "vxp/formats/package_reader.h"
#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/shader_program.h"

namespace vxp {

static_assert(GpuSvo::kBinding == BINDING_SVO_NODES, "svo_traversal.glsl SvoNodes");

namespace {

// Node indices and point ids are 32-bit in the shader, and 0xFFFFFFFF is the EMPTY slot of the SSBVB.
constexpr std::uint64_t kMaxIds = 0xFFFFFFFEull;

std::string svo_label(std::uint32_t level) {
  return pkg::section_label(static_cast<std::uint32_t>(pkg::SectionKind::svo_nodes), level);
}

}  // namespace

GpuSvo::GpuSvo(const PackageReader& reader, std::uint32_t level) : level_(level) {
  if (level > kMaxLevel)
    throw_bad_input(reader.path(), svo_label(level),
                    "the SVO ray tracer handles levels up to " + std::to_string(kMaxLevel));

  std::vector<glm::uvec2> nodes;
  // Nodes the previous level's masks announce; the root level has at most one.
  std::uint64_t expected = 1;
  for (std::uint32_t l = 0; l < level; ++l) {
    const SectionInfo* section = reader.find(pkg::SectionKind::svo_nodes, l);
    if (!section) throw_bad_input(reader.path(), svo_label(l), "the package has no such level");
    const auto masks = reader.read(*section);
    if (masks.size() != section->item_count)
      throw_bad_input(reader.path(), section->label(),
                      std::to_string(masks.size()) + " bytes for " + std::to_string(section->item_count) +
                          " nodes (one u8 child mask a node)");
    // Level 0 holds the root or, for an empty object, nothing; below, exactly the announced children.
    if (l == 0 ? masks.size() > 1 : masks.size() != expected)
      throw_bad_input(reader.path(), section->label(),
                      std::to_string(masks.size()) + " nodes where " +
                          (l == 0 ? std::string("at most 1 (the root)")
                                  : svo_label(l - 1) + "'s child masks give " + std::to_string(expected)));
    if (nodes.size() + masks.size() > kMaxIds)
      throw_bad_input(reader.path(), section->label(), "more than 2^32 - 2 octree nodes");

    // The children of this level follow it in the buffer, except below the last level, where they are
    // the points of `level` and are numbered from 0 like lod_points[level].
    const std::uint64_t children_base = l + 1 < level ? nodes.size() + masks.size() : 0;
    std::uint64_t children = 0;
    nodes.reserve(nodes.size() + masks.size());
    for (std::size_t i = 0; i < masks.size(); ++i) {
      const auto mask = static_cast<std::uint32_t>(masks[i]);
      if (mask == 0)
        throw_bad_input(reader.path(), section->label(),
                        "node " + std::to_string(i) + " has no children (an occupied cell has an occupied child)");
      nodes.emplace_back(mask, static_cast<std::uint32_t>(children_base + children));
      children += static_cast<std::uint64_t>(std::popcount(mask));
      if (children_base + children > kMaxIds)
        throw_bad_input(reader.path(), section->label(), "more than 2^32 - 2 nodes or points below this level");
    }
    expected = children;
  }
  node_count_ = nodes.size();

  if (level == 0) {
    // No masks to count the root by: the octree's root level if stored, otherwise the points.
    const SectionInfo* count_from = reader.find(pkg::SectionKind::svo_nodes, 0);
    if (!count_from) count_from = reader.find(pkg::SectionKind::lod_points, 0);
    if (!count_from)
      throw_bad_input(reader.path(), svo_label(0), "the package has neither svo_nodes[0] nor lod_points[0]");
    if (count_from->item_count > 1)
      throw_bad_input(reader.path(), count_from->label(), "more than one cell at level 0");
    expected = count_from->item_count;
  }
  leaf_count_ = expected;
  // The ids index lod_points[level]: a package whose points and octree disagree would draw wrong cells.
  if (const SectionInfo* points = reader.find(pkg::SectionKind::lod_points, level);
      points && points->item_count != leaf_count_)
    throw_bad_input(reader.path(), points->label(),
                    std::to_string(points->item_count) + " points where " +
                        (level == 0 ? std::string("level 0 has ") : svo_label(level - 1) + "'s child masks give ") +
                        std::to_string(leaf_count_));

  if (level == 0)
    nodes.emplace_back(leaf_count_ ? 1u : 0u, 0u);
  else if (nodes.empty())
    nodes.emplace_back(0u, 0u);
  gpu_bytes_ = nodes.size() * sizeof(glm::uvec2);

  GLint64 max_block = 0;
  glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &max_block);
  check_gl("glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE)");
  if (gpu_bytes_ > static_cast<std::uint64_t>(max_block))
    throw_environment(reader.path(), "the octree down to level " + std::to_string(level) + " needs " +
                                         std::to_string(gpu_bytes_) + " bytes of SSBO; this GL allows " +
                                         std::to_string(max_block));
  glCreateBuffers(1, &buffer_);
  glNamedBufferStorage(buffer_, static_cast<GLsizeiptr>(gpu_bytes_), nodes.data(), 0);
  check_gl("glNamedBufferStorage(svo nodes)");
}

GpuSvo::~GpuSvo() { glDeleteBuffers(1, &buffer_); }

void GpuSvo::bind(const ShaderProgram& program) const {
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kBinding, buffer_);
  glProgramUniform1ui(program.id(), program.uniform("svo_level"), level_);
  check_gl("GpuSvo::bind");
}

std::vector<glm::uvec2> GpuSvo::download_nodes() const {
  std::vector<glm::uvec2> out(gpu_bytes_ / sizeof(glm::uvec2));
  glGetNamedBufferSubData(buffer_, 0, static_cast<GLsizeiptr>(gpu_bytes_), out.data());
  check_gl("glGetNamedBufferSubData(svo nodes)");
  return out;
}

}  // namespace vxp
