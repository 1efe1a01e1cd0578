// A triangle object: the `mesh` mode's reference (the source triangles of a package) and the triangle objects
// of a mixed scene. Drawn into the same G-buffer as voxels, marked as triangles in the stencil so that the
// voxel smoothing never touches it (paper 5.3).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <glm/mat4x4.hpp>

#include "vxp/formats/materials.h"
#include "vxp/runtime/camera.h"

namespace vxp {

class ShaderProgram;

// How texture coordinates outside [0, 1] fold back (glTF sampler wrap modes).
enum class TextureWrapMode { repeat, clamp_to_edge, mirrored_repeat };

// What one material's triangles sample per fragment, as the voxelizer samples the same texture per part: the
// base-colour texture, bilinear at the interpolated uv, multiplying the corner colour (rgb) and the corner alpha
// factor (a); and glTF alphaMode MASK (BLEND arrives as MASK at 0.5): a fragment is drawn only where that alpha
// reaches `alpha_cutoff`.
struct MeshTexturing {
  int width = 0, height = 0;
  std::vector<float> rgba;  // width * height * 4, linear RGB and alpha, row 0 the top (uv (0, 0)); empty: none
  TextureWrapMode wrap_s = TextureWrapMode::repeat, wrap_t = TextureWrapMode::repeat;
  float alpha_cutoff = -1;  // < 0: not masked
};

struct MeshData {
  std::vector<std::array<double, 3>> corners;  // 3 per triangle, object coordinates
  std::vector<std::array<float, 3>> colours;   // linear RGB, 3 per triangle, or empty (grey)
  std::vector<std::array<float, 3>> normals;   // unit, 3 per triangle (the source file's own), or empty (welded)
  // glTF metallic-roughness materials (shaded as a package's materials are), and each triangle's index into them;
  // empty materials: the plain model; empty material: every triangle has material 0.
  std::vector<MaterialParameters> materials;
  std::vector<std::uint16_t> material;
  // Texturing by material index (an entry without a value: the corner colours alone), or empty; with per corner
  // the uv it is sampled at and the alpha factor (base colour alpha x vertex colour alpha), or empty (0, 1).
  std::vector<std::optional<MeshTexturing>> texturing;
  std::vector<std::array<float, 2>> uvs;
  std::vector<float> alphas;
};

class MeshObject {
 public:
  // Uploads the triangles with the mesh's own normals where it has them (what the file says: a faceted file stays
  // faceted), else with smooth normals: corners at the same position are welded and their normals averaged
  // weighted by the corner angle, so the reference shades as the surface it samples. Corners are
  // stored relative to the bounds centre (floats stay precise far from the origin). Needs a current context.
  explicit MeshObject(const MeshData& mesh, const glm::dmat4& placement = glm::dmat4(1));
  ~MeshObject();
  MeshObject(const MeshObject&) = delete;
  MeshObject& operator=(const MeshObject&) = delete;

  const glm::dmat4& model() const { return model_; }  // stored coordinates -> world
  void set_placement(const glm::dmat4& placement);    // moves it (the triangles stay on the GPU)
  Sphere bounds() const { return bounds_; }           // world
  std::uint64_t triangle_count() const { return triangles_; }
  std::uint64_t gpu_bytes() const { return bytes_; }
  const std::vector<MaterialParameters>& materials() const { return materials_; }
  // Draws the triangles with `program` (mesh.vert, mesh.frag) in use: one draw per run of triangles that share a
  // texturing, binding its texture and setting its uniforms.
  void draw(const ShaderProgram& program) const;

 private:
  glm::dmat4 model_;
  Sphere bounds_;
  glm::dvec3 centre_{0}, corner_{0};  // of the triangles' bounds, mesh coordinates
  std::uint64_t triangles_ = 0;
  std::uint64_t bytes_ = 0;
  std::vector<MaterialParameters> materials_;
  // Triangle runs in draw order, each with its texture (0: none) and alpha cutoff (< 0: none).
  struct Run {
    std::uint64_t first = 0, count = 0;  // triangles
    unsigned texture = 0;
    float cutoff = -1;
  };
  std::vector<Run> runs_;
  unsigned vertex_array_ = 0, buffer_ = 0;
};

}  // namespace vxp
