#include "vxp/runtime/mesh_object.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <map>

#include "vxp/formats/error.h"
#include "vxp/runtime/gl_check.h"

namespace vxp {

namespace {

struct Vertex {
  float position[3];
  float normal[3];
  float colour[3];
};

}  // namespace

void MeshObject::set_placement(const glm::dmat4& placement) {
  model_ = placement * glm::translate(glm::dmat4(1), centre_);
  const glm::dvec3 world_centre(placement * glm::dvec4(centre_, 1));
  const double radius = glm::length(glm::dvec3(placement * glm::dvec4(corner_, 1)) - world_centre);
  bounds_ = {world_centre, std::max(radius, 1e-12)};
}

MeshObject::MeshObject(const MeshData& mesh, const glm::dmat4& placement) {
  if (mesh.corners.size() % 3 != 0 || (!mesh.colours.empty() && mesh.colours.size() != mesh.corners.size()) ||
      (!mesh.normals.empty() && mesh.normals.size() != mesh.corners.size()))
    throw Error(ErrorKind::usage,
                "MeshObject: corners must come in threes, with one colour and one normal per corner or none");
  triangles_ = mesh.corners.size() / 3;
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
  std::vector<Vertex> vertices(mesh.corners.size());
  for (std::size_t i = 0; i < mesh.corners.size(); ++i) {
    const glm::dvec3 p = corner(i) - centre;
    glm::dvec3 n(0, 0, 1);
    if (!mesh.normals.empty()) {
      n = glm::dvec3(mesh.normals[i][0], mesh.normals[i][1], mesh.normals[i][2]);
    } else if (auto it = normals.find(mesh.corners[i]); it != normals.end()) {
      n = it->second;
    }
    n = glm::length(n) > 0 ? glm::normalize(n) : glm::dvec3(0, 0, 1);
    const auto colour = mesh.colours.empty() ? std::array<float, 3>{0.6f, 0.6f, 0.6f} : mesh.colours[i];
    vertices[i] = {
        {float(p.x), float(p.y), float(p.z)}, {float(n.x), float(n.y), float(n.z)}, {colour[0], colour[1], colour[2]}};
  }
  glCreateVertexArrays(1, &vertex_array_);
  glCreateBuffers(1, &buffer_);
  bytes_ = std::max<std::size_t>(vertices.size(), 1) * sizeof(Vertex);
  glNamedBufferStorage(buffer_, static_cast<GLsizeiptr>(bytes_), vertices.empty() ? nullptr : vertices.data(), 0);
  glVertexArrayVertexBuffer(vertex_array_, 0, buffer_, 0, sizeof(Vertex));
  for (GLuint a = 0; a < 3; ++a) {
    glVertexArrayAttribFormat(vertex_array_, a, 3, GL_FLOAT, GL_FALSE, a * 12);
    glVertexArrayAttribBinding(vertex_array_, a, 0);
    glEnableVertexArrayAttrib(vertex_array_, a);
  }
  check_gl("mesh upload");
}

MeshObject::~MeshObject() {
  glDeleteBuffers(1, &buffer_);
  glDeleteVertexArrays(1, &vertex_array_);
}

void MeshObject::draw() const {
  glBindVertexArray(vertex_array_);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(triangles_ * 3));
}

}  // namespace vxp
