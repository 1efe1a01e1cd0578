// Materials are shaded alike by every mode (issue 24): a glTF sphere written here whose two halves have materials
// that differ in metallic, roughness and emissive, converted (the package's materials section) and rendered by the
// voxel modes and by the mesh reference (the materials read from the file), through the one metallic-roughness BRDF
// of the shading pass. The voxel frames must match the reference within 30 dB PSNR, over the interior (the shading)
// and over every pixel either covers (with the silhouette, which the surface slabs keep within a fraction of a
// cell), and the reference must differ from the same triangles shaded without their materials, so the test fails
// if either side drops them.
#include <gtest/gtest.h>

#include <cmath>

#include "render_support.h"
#include "test_support.h"
#include "tests/voxelize/analytic_meshes.h"
#include "tests/voxelize/gltf_fixture.h"
#include "tools/render/frame_comparison.h"
#include "tools/render/frame_output.h"
#include "tools/render/reference_mesh.h"
#include "vxp/runtime/gl_context.h"

namespace vxp::test {
namespace {

// A unit icosphere (5120 triangles, its own smooth normals) as a glTF file: triangles of x < 0 take material 0, a
// red rough dielectric; the others material 1, a gold-like smoother metal that glows blue.
std::filesystem::path write_two_material_sphere(const std::filesystem::path& dir) {
  const TriangleSoup sphere = icosphere({0, 0, 0}, 1.0, 4);
  std::vector<float> positions[2], normals[2];
  for (std::size_t t = 0; t < sphere.triangle_count(); ++t) {
    double x = 0;
    for (int k = 0; k < 3; ++k) x += sphere.corners[3 * t + k][0];
    const int half = x < 0 ? 0 : 1;
    for (int k = 0; k < 3; ++k) {
      const auto& c = sphere.corners[3 * t + k];
      const double length = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
      for (int i = 0; i < 3; ++i) {
        positions[half].push_back(static_cast<float>(c[i]));
        normals[half].push_back(static_cast<float>(c[i] / length));
      }
    }
  }
  GltfBuilder gltf;
  nlohmann::json primitives = nlohmann::json::array();
  for (int half = 0; half < 2; ++half) {
    const int position = gltf.add_floats(positions[half], 3, "VEC3");
    const int normal = gltf.add_floats(normals[half], 3, "VEC3");
    primitives.push_back({{"attributes", {{"POSITION", position}, {"NORMAL", normal}}}, {"material", half}});
  }
  gltf.doc["meshes"] = {{{"primitives", primitives}}};
  gltf.doc["materials"] = {
      {{"name", "rough red dielectric"},
       {"pbrMetallicRoughness",
        {{"baseColorFactor", {0.8, 0.15, 0.1, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.9}}}},
      {{"name", "glowing gold metal"},
       {"pbrMetallicRoughness",
        {{"baseColorFactor", {0.95, 0.75, 0.35, 1.0}}, {"metallicFactor", 1.0}, {"roughnessFactor", 0.45}}},
       {"emissiveFactor", {0.05, 0.1, 0.3}}}};
  gltf.doc["nodes"] = {{{"mesh", 0}}};
  gltf.doc["scenes"] = {{{"nodes", {0}}}};
  gltf.doc["scene"] = 0;
  return gltf.write(dir / "two_materials.gltf");
}

TEST(MaterialShading, VoxelModesAndTheMeshReferenceShadeTheTwoMaterialsAlike) {
#ifdef VXP_TEST_CARRIED_PACKAGES_ONLY
  GTEST_SKIP() << "reads a glTF file (and PNG), which the GPU bundle's gl-tests forward to modules it does not carry";
#endif
  const auto dir = scratch_dir();
  const TriangleSoup soup = import_mesh(write_two_material_sphere(dir));
  ASSERT_EQ(soup.materials.size(), 2u);
  ASSERT_TRUE(soup.materials[1].metallic_roughness);
  constexpr std::uint32_t kLevel = 9;
  const auto package = converted_package("two-materials", soup, kLevel);
  GlContext context;
  const MeshData mesh = reference_mesh_of(soup);
  ASSERT_EQ(mesh.materials.size(), 2u);
  MeshData plain = mesh;  // the same triangles and colours, shaded without their materials
  plain.materials.clear();
  plain.material.clear();
  // Both halves in view, the light from the upper left (the default), so both the diffuse half and the highlight
  // and glow of the metal half are in the frame.
  const Camera camera = orbit_around(package, 0, 15);
  for (const RenderMode mode : {RenderMode::ssbvb, RenderMode::raytrace, RenderMode::points}) {
    // Level 9 at 320x320: cells about half a pixel. At the renderer's own level (cells up to a pixel) the
    // colour PSNR with the silhouette was 29.99 dB when measured, 39.6 over the interior.
    const RenderSettings settings = test_settings(320, mode, static_cast<int>(kLevel));
    const FrameImages voxels = render_package(package, settings, camera);
    const FrameImages reference = render_mesh(mesh, settings, camera);
    const FrameImages reference_plain = render_mesh(plain, settings, camera);
    const double cell = cell_size(package, kLevel);
    if (const char* d = std::getenv("VXP_DEBUG_IMAGES")) {
      write_colour_image(voxels, std::string(d) + "/" + to_string(mode) + ".png");
      write_colour_image(reference, std::string(d) + "/mesh.png");
      write_colour_image(reference_plain, std::string(d) + "/plain.png");
    }
    const FrameComparison c = compare_frames(voxels, reference, cell);
    // The interior's PSNR: the shading, without the silhouette's aliasing (FrameComparison::interior_colour_psnr).
    const double psnr = c.interior_colour_psnr;
    const double psnr_plain = compare_frames(voxels, reference_plain, cell).interior_colour_psnr;
    const double materials_matter = compare_frames(reference, reference_plain, cell).interior_colour_psnr;
    std::printf(
        "[ measure  ] %s: interior PSNR %.2f dB against the reference (%.2f with the silhouette, IoU %.4f), "
        "%.2f against it without materials; the reference with against without: %.2f\n",
        to_string(mode), psnr, c.colour_psnr, c.silhouette_iou, psnr_plain, materials_matter);
    EXPECT_GE(psnr, 30.0) << to_string(mode);
    EXPECT_GE(c.colour_psnr, 30.0) << to_string(mode) << ": with the silhouette (surface slabs, issue 26)";
    EXPECT_GE(c.silhouette_iou, 0.99) << to_string(mode);
    EXPECT_LE(materials_matter, 25.0) << "the two shadings must differ for the comparison to mean anything";
    EXPECT_GE(psnr - psnr_plain, 5.0) << to_string(mode);
  }
}

}  // namespace
}  // namespace vxp::test
