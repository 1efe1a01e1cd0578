// Real textured models against the mesh reference (issue 24), at the level whose voxels are about a pixel (the
// renderer's own choice): Keenan Crane's Spot (an OBJ with a texture, given a material file written here; from the
// shared models folder beside the checkout, skipped where it is absent) and BoxTextured of Debian's
// assimp-testmodels (a glTF with a base-colour texture and a metallic-roughness material; scripts/setup installs it,
// skipped where it is not installed), each from two sides.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "render_support.h"
#include "test_support.h"
#include "tools/render/frame_comparison.h"
#include "tools/render/frame_output.h"
#include "tools/render/reference_mesh.h"
#include "vxp/runtime/gl_context.h"

namespace vxp::test {
namespace {

// The colour PSNR over every pixel either covers must reach issue 24's 25 dB, and the interior's
// (FrameComparison::interior_colour_psnr) its own bound. Measured on llvmpipe at 192x192, level 8, with the surface
// slabs (issue 26): Spot 26.5 / 26.2 dB (interior 30.9 / 29.6), BoxTextured 29.0 / 28.0 (33.9 / 33.7); with whole
// cubes the silhouette's dilation took them to 18.5-18.6 and 22.4-23.1.
void expect_close_in_colour(const std::string& name, const TriangleSoup& soup, double interior_psnr_bound) {
  ASSERT_FALSE(soup.textures.empty()) << name << ": the texture did not arrive";
  const auto package = converted_package(name, soup, 9);
  GlContext context;
  const MeshData mesh = reference_mesh_of(soup);
  for (const auto& [yaw, pitch] : {std::pair{30.0, 20.0}, std::pair{210.0, -10.0}}) {
    const Camera camera = orbit_around(package, yaw, pitch);
    const RenderSettings settings = test_settings(192, RenderMode::ssbvb);  // lod -1: a cell about a pixel
    FrameStats stats;
    const FrameImages voxels = render_package(package, settings, camera, glm::dmat4(1), &stats);
    const FrameImages reference = render_mesh(mesh, settings, camera);
    const auto level = static_cast<std::uint32_t>(stats.level);
    const FrameComparison c = compare_frames(voxels, reference, cell_size(package, level));
    std::printf("[ measure  ] %s, yaw %.0f: level %u, colour PSNR %.2f dB (interior %.2f), silhouette IoU %.4f\n",
                name.c_str(), yaw, level, c.colour_psnr, c.interior_colour_psnr, c.silhouette_iou);
    if (const char* d = std::getenv("VXP_DEBUG_IMAGES")) {
      write_colour_image(voxels, std::string(d) + "/" + name + std::to_string(int(yaw)) + "-ssbvb.png");
      write_colour_image(reference, std::string(d) + "/" + name + std::to_string(int(yaw)) + "-mesh.png");
    }
    EXPECT_GE(c.colour_psnr, 25.0) << name << " yaw " << yaw;
    EXPECT_GE(c.interior_colour_psnr, interior_psnr_bound) << name << " yaw " << yaw;
    EXPECT_GE(c.silhouette_iou, 0.99) << name << " yaw " << yaw;
  }
}

TEST(TexturedModels, SpotGivenItsMaterialFileMatchesTheMeshReferenceInColour) {
#ifdef VXP_TEST_CARRIED_PACKAGES_ONLY
  GTEST_SKIP() << "reads a glTF file (and PNG), which the GPU bundle's gl-tests forward to modules it does not carry";
#endif
  const std::filesystem::path dir = VXP_SHARED_MODELS "/spot";
  if (!std::filesystem::exists(dir / "spot_triangulated.obj"))
    GTEST_SKIP() << dir << " is absent (the shared models folder beside the checkout)";
  // The OBJ names no material library: give it one, naming the texture, as a user would.
  const auto scratch = scratch_dir();
  std::ifstream source(dir / "spot_triangulated.obj");
  std::stringstream text;
  text << source.rdbuf();
  std::ofstream(scratch / "spot.obj") << "mtllib spot.mtl\nusemtl spot\n" << text.str();
  std::ofstream(scratch / "spot.mtl") << "newmtl spot\nKd 1 1 1\nmap_Kd " << (dir / "spot_texture.png").string()
                                      << "\n";
  // The spots' edges and the horns, a pixel off, carry the interior's error.
  expect_close_in_colour("spot", import_mesh(scratch / "spot.obj"), 28.0);
}

TEST(TexturedModels, AssimpBoxTexturedMatchesTheMeshReferenceInColour) {
#ifdef VXP_TEST_CARRIED_PACKAGES_ONLY
  GTEST_SKIP() << "reads a glTF file (and PNG), which the GPU bundle's gl-tests forward to modules it does not carry";
#endif
  const std::filesystem::path gltf = VXP_ASSIMP_GLTF2 "/BoxTextured-glTF/BoxTextured.gltf";
  if (!std::filesystem::exists(gltf)) GTEST_SKIP() << gltf << " is absent (Debian's assimp-testmodels)";
  const TriangleSoup soup = import_mesh(gltf);
  ASSERT_TRUE(soup.materials.front().metallic_roughness);
  // Measured: interior 29.2 and 30.9 dB.
  expect_close_in_colour("box-textured", soup, 32.0);
}

}  // namespace
}  // namespace vxp::test
