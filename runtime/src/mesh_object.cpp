#include "vxp/runtime/mesh_object.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <map>

#include "gpu_contracts.h"
#include "vxp/formats/error.h"
#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/shader_program.h"

namespace vxp {

namespace {

struct Vertex {
  float position[3];
  float normal[3];
  float colour[3];
  std::uint32_t material;
  float uv[2];
  float alpha;  // the mask's alpha factor
};

GLenum gl_wrap(TextureWrapMode wrap) {
  if (wrap == TextureWrapMode::clamp_to_edge) return GL_CLAMP_TO_EDGE;
  if (wrap == TextureWrapMode::mirrored_repeat) return GL_MIRRORED_REPEAT;
  return GL_REPEAT;
}

// The texturing's image as a bilinear RGBA32F texture without mipmaps (the voxelizer samples bilinearly too); a
// 1x1 texel of ones where it has none.
GLuint make_texture(const MeshTexturing& t) {
  const bool image = !t.rgba.empty();
  const int w = image ? t.width : 1, h = image ? t.height : 1;
  const float one[4] = {1, 1, 1, 1};
  GLuint texture = 0;
  glCreateTextures(GL_TEXTURE_2D, 1, &texture);
  glTextureStorage2D(texture, 1, GL_RGBA32F, w, h);
  glTextureSubImage2D(texture, 0, 0, 0, w, h, GL_RGBA, GL_FLOAT, image ? t.rgba.data() : one);
  glTextureParameteri(texture, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(texture, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(texture, GL_TEXTURE_WRAP_S, static_cast<GLint>(gl_wrap(t.wrap_s)));
  glTextureParameteri(texture, GL_TEXTURE_WRAP_T, static_cast<GLint>(gl_wrap(t.wrap_t)));
  return texture;
}

}  // namespace

void MeshObject::set_placement(const glm::dmat4& placement) {
  model_ = placement * glm::translate(glm::dmat4(1), centre_);
  const glm::dvec3 world_centre(placement * glm::dvec4(centre_, 1));
  const double radius = glm::length(glm::dvec3(placement * glm::dvec4(corner_, 1)) - world_centre);
  bounds_ = {world_centre, std::max(radius, 1e-12)};
}

MeshObject::MeshObject(const MeshData& mesh, const glm::dmat4& placement) {
  if (mesh.corners.size() % 3 != 0 || (!mesh.colours.empty() && mesh.colours.size() != mesh.corners.size()) ||
      (!mesh.normals.empty() && mesh.normals.size() != mesh.corners.size()) ||
      (!mesh.material.empty() && mesh.material.size() * 3 != mesh.corners.size()))
    throw Error(ErrorKind::usage,
                "MeshObject: corners must come in threes, with one colour and one normal per corner "
                "or none, and one material per triangle or none");
  if ((!mesh.uvs.empty() && mesh.uvs.size() != mesh.corners.size()) ||
      (!mesh.alphas.empty() && mesh.alphas.size() != mesh.corners.size()))
    throw Error(ErrorKind::usage, "MeshObject: one uv and one alpha factor per corner, or none");
  for (const std::uint16_t m : mesh.material)
    if ((!mesh.materials.empty() && m >= mesh.materials.size()) ||
        (!mesh.texturing.empty() && m >= mesh.texturing.size()))
      throw Error(ErrorKind::usage, "MeshObject: a triangle names material " + std::to_string(m) + " of " +
                                        std::to_string(std::max(mesh.materials.size(), mesh.texturing.size())));
  for (const auto& t : mesh.texturing)
    if (t && !t->rgba.empty() &&
        (t->width <= 0 || t->height <= 0 || t->rgba.size() != std::size_t(t->width) * t->height * 4))
      throw Error(ErrorKind::usage, "MeshObject: a texture's texels do not match its size");
  triangles_ = mesh.corners.size() / 3;
  materials_ = mesh.materials;
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (const auto& c : mesh.corners) {
    const glm::dvec3 p(c[0], c[1], c[2]);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  if (lo.x > hi.x) lo = hi = glm::dvec3(0);
  const glm::dvec3 centre = (lo + hi) / 2.0;
  centre_ = centre;
  corner_ = hi;
  set_placement(placement);

  // Without normals of its own: weld by exact position and accumulate angle-weighted face normals per welded
  // vertex.
  std::map<std::array<double, 3>, glm::dvec3> normals;
  auto corner = [&](std::size_t i) { return glm::dvec3(mesh.corners[i][0], mesh.corners[i][1], mesh.corners[i][2]); };
  for (std::size_t t = 0; t < triangles_ && mesh.normals.empty(); ++t) {
    const glm::dvec3 p[3] = {corner(3 * t), corner(3 * t + 1), corner(3 * t + 2)};
    const glm::dvec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
    const double length = glm::length(n);
    if (!(length > 0) || !std::isfinite(length)) continue;
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
      const double angle = std::acos(std::clamp(glm::dot(a, b) / (glm::length(a) * glm::length(b)), -1.0, 1.0));
      normals[mesh.corners[3 * t + k]] += n / length * (std::isfinite(angle) ? angle : 0.0);
    }
  }
  // Triangles in draw order: grouped by texturing (stable, so a mesh without any keeps its order) into runs.
  auto texturing_of = [&](std::size_t t) -> const MeshTexturing* {
    const std::size_t m = mesh.material.empty() ? 0 : mesh.material[t];
    return m < mesh.texturing.size() && mesh.texturing[m] ? &*mesh.texturing[m] : nullptr;
  };
  std::vector<std::uint32_t> order(triangles_);
  for (std::size_t t = 0; t < triangles_; ++t) order[t] = static_cast<std::uint32_t>(t);
  auto run_key = [&](std::uint32_t t) -> std::size_t {
    return texturing_of(t) ? 1 + (mesh.material.empty() ? 0 : mesh.material[t]) : 0;
  };
  if (!mesh.texturing.empty())
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return run_key(a) < run_key(b); });
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (i == 0 || run_key(order[i]) != run_key(order[i - 1])) {
      Run run;
      run.first = i;
      if (const MeshTexturing* t = texturing_of(order[i])) {
        run.texture = make_texture(*t);
        run.cutoff = t->alpha_cutoff;
        bytes_ += std::max<std::size_t>(t->rgba.size(), 4) * 4;
      }
      runs_.push_back(run);
    }
    ++runs_.back().count;
  }
  std::vector<Vertex> vertices(mesh.corners.size());
  for (std::size_t out = 0; out < mesh.corners.size(); ++out) {
    const std::size_t i = 3 * std::size_t(order[out / 3]) + out % 3;
    const glm::dvec3 p = corner(i) - centre;
    glm::dvec3 n(0, 0, 1);
    if (!mesh.normals.empty()) {
      n = glm::dvec3(mesh.normals[i][0], mesh.normals[i][1], mesh.normals[i][2]);
    } else if (auto it = normals.find(mesh.corners[i]); it != normals.end()) {
      n = it->second;
    }
    n = glm::length(n) > 0 ? glm::normalize(n) : glm::dvec3(0, 0, 1);
    const auto colour = mesh.colours.empty() ? std::array<float, 3>{0.6f, 0.6f, 0.6f} : mesh.colours[i];
    const std::uint32_t material = mesh.material.empty() ? 0 : mesh.material[i / 3];
    const auto uv = mesh.uvs.empty() ? std::array<float, 2>{0.0f, 0.0f} : mesh.uvs[i];
    vertices[out] = {{float(p.x), float(p.y), float(p.z)},
                     {float(n.x), float(n.y), float(n.z)},
                     {colour[0], colour[1], colour[2]},
                     material,
                     {uv[0], uv[1]},
                     mesh.alphas.empty() ? 1.0f : mesh.alphas[i]};
  }
  glCreateVertexArrays(1, &vertex_array_);
  glCreateBuffers(1, &buffer_);
  // The vertex buffer's own size (bytes_ also counts the textures above).
  const std::size_t vertex_bytes = std::max<std::size_t>(vertices.size(), 1) * sizeof(Vertex);
  bytes_ += vertex_bytes;
  glNamedBufferStorage(buffer_, static_cast<GLsizeiptr>(vertex_bytes), vertices.empty() ? nullptr : vertices.data(), 0);
  glVertexArrayVertexBuffer(vertex_array_, 0, buffer_, 0, sizeof(Vertex));
  for (GLuint a = 0; a < 3; ++a) {
    glVertexArrayAttribFormat(vertex_array_, a, 3, GL_FLOAT, GL_FALSE, a * 12);
    glVertexArrayAttribBinding(vertex_array_, a, 0);
    glEnableVertexArrayAttrib(vertex_array_, a);
  }
  glVertexArrayAttribIFormat(vertex_array_, 3, 1, GL_UNSIGNED_INT, offsetof(Vertex, material));
  glVertexArrayAttribFormat(vertex_array_, 4, 2, GL_FLOAT, GL_FALSE, offsetof(Vertex, uv));
  glVertexArrayAttribFormat(vertex_array_, 5, 1, GL_FLOAT, GL_FALSE, offsetof(Vertex, alpha));
  for (GLuint a = 3; a < 6; ++a) {
    glVertexArrayAttribBinding(vertex_array_, a, 0);
    glEnableVertexArrayAttrib(vertex_array_, a);
  }
  check_gl("mesh upload");
}

MeshObject::~MeshObject() {
  for (const Run& run : runs_)
    if (run.texture) glDeleteTextures(1, &run.texture);
  glDeleteBuffers(1, &buffer_);
  glDeleteVertexArrays(1, &vertex_array_);
}

void MeshObject::draw(const ShaderProgram& program) const {
  glBindVertexArray(vertex_array_);
  const int cutoff = program.uniform("alpha_cutoff"), textured = program.uniform("textured");
  for (const Run& run : runs_) {
    glUniform1f(cutoff, run.cutoff);
    glUniform1i(textured, run.texture != 0);
    if (run.texture) glBindTextureUnit(UNIT_MESH_TEXTURE, run.texture);
    glDrawArrays(GL_TRIANGLES, static_cast<GLint>(run.first * 3), static_cast<GLsizei>(run.count * 3));
  }
}

}  // namespace vxp
