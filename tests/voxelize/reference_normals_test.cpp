// The mesh reference draws what the file says (issue 24): a faceted low-poly sphere written as glTF with flat NORMALs
// is drawn faceted by the `mesh` mode (every pixel's normal is its face's), while the same triangles without normals
// are drawn with welded smooth normals (pixels far from any face normal). A real EGL context (llvmpipe here).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "analytic_meshes.h"
#include "gltf_fixture.h"
#include "test_support.h"
#include "tools/render/reference_mesh.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/renderer.h"

namespace vxp::test {
namespace {

// An icosahedron subdivided once (80 faces), each corner carrying its face's normal, as glTF; or, with
// `with_normals` false, the same triangles without NORMAL.
std::filesystem::path write_faceted_sphere(const std::filesystem::path& path, bool with_normals) {
  const TriangleSoup soup = icosphere({0, 0, 0}, 1.0, 1);
  std::vector<float> positions, normals;
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    glm::dvec3 p[3];
    for (int k = 0; k < 3; ++k)
      p[k] = {soup.corners[3 * t + k][0], soup.corners[3 * t + k][1], soup.corners[3 * t + k][2]};
    const glm::dvec3 n = glm::normalize(glm::cross(p[1] - p[0], p[2] - p[0]));
    for (int k = 0; k < 3; ++k) {
      positions.insert(positions.end(), {float(p[k].x), float(p[k].y), float(p[k].z)});
      normals.insert(normals.end(), {float(n.x), float(n.y), float(n.z)});
    }
  }
  GltfBuilder gltf;
  nlohmann::json attributes = {{"POSITION", gltf.add_floats(positions, 3, "VEC3")}};
  if (with_normals) attributes["NORMAL"] = gltf.add_floats(normals, 3, "VEC3");
  gltf.doc["meshes"] = {{{"primitives", {{{"attributes", attributes}}}}}};
  gltf.doc["nodes"] = {{{"mesh", 0}}};
  gltf.doc["scenes"] = {{{"nodes", {0}}}};
  gltf.doc["scene"] = 0;
  return gltf.write(path);
}

struct NormalFigures {
  std::size_t pixels = 0;
  double mean_degrees = 0, max_degrees = 0;  // from each pixel's normal to the nearest face normal
};

NormalFigures draw(const std::filesystem::path& path) {
  const TriangleSoup soup = import_mesh(path);
  const MeshData data = reference_mesh_of(soup);
  const MeshObject object(data);
  RenderSettings settings;
  settings.width = settings.height = 160;
  settings.mode = RenderMode::mesh;
  Renderer renderer(settings);
  Scene scene;
  scene.meshes.push_back(&object);
  Camera camera;
  camera.eye = {0.4, 0.9, 2.6};
  renderer.render(scene, camera);
  const FrameImages frame = renderer.read_back();
  // The face normals in view space (the G-buffer's).
  const glm::dmat3 view(view_rotation(camera));
  std::vector<glm::dvec3> faces;
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    glm::dvec3 p[3];
    for (int k = 0; k < 3; ++k)
      p[k] = {soup.corners[3 * t + k][0], soup.corners[3 * t + k][1], soup.corners[3 * t + k][2]};
    faces.push_back(view * glm::normalize(glm::cross(p[1] - p[0], p[2] - p[0])));
  }
  NormalFigures f;
  for (std::size_t i = 0; i < frame.pixels(); ++i) {
    if (frame.coverage[i] != 1) continue;
    const glm::dvec3 n =
        glm::normalize(glm::dvec3(frame.normal[3 * i], frame.normal[3 * i + 1], frame.normal[3 * i + 2]));
    double best = 180;
    for (const auto& face : faces)
      best = std::min(best, glm::degrees(std::acos(std::clamp(glm::dot(n, face), -1.0, 1.0))));
    f.mean_degrees += best;
    f.max_degrees = std::max(f.max_degrees, best);
    ++f.pixels;
  }
  if (f.pixels) f.mean_degrees /= static_cast<double>(f.pixels);
  std::printf("[ measure  ] %s: %zu pixels, angle to the nearest face normal mean %.3f, max %.3f degrees\n",
              path.filename().c_str(), f.pixels, f.mean_degrees, f.max_degrees);
  return f;
}

TEST(ReferenceNormals, AFacetedFileDrawsFacetedAndOneWithoutNormalsDrawsSmooth) {
  GlContext context;
  const auto dir = scratch_dir();
  const NormalFigures faceted = draw(write_faceted_sphere(dir / "faceted.gltf", true));
  const NormalFigures smooth = draw(write_faceted_sphere(dir / "smooth.gltf", false));
  EXPECT_GT(faceted.pixels, 5000u);
  EXPECT_EQ(faceted.pixels, smooth.pixels);  // the same triangles
  EXPECT_LT(faceted.mean_degrees, 0.5);
  EXPECT_LT(faceted.max_degrees, 2.0);
  EXPECT_GT(smooth.mean_degrees, 4.0);  // welded normals across 80 faces (about 24 degrees between neighbours)
}

}  // namespace
}  // namespace vxp::test
