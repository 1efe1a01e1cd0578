// The mesh reference follows alphaMode MASK as the voxelizer does (issue 24), so that comparing voxels with it stays
// fair: the checkerboard-masked quad (tests/voxelize/masked_quad.h), drawn by the mesh mode (texture alpha sampled
// per fragment, discarded below alphaCutoff) and by ssbvb from its package, has the same silhouette; the same
// triangles drawn without the mask (the control) do not.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "render_support.h"
#include "test_support.h"
#include "tests/voxelize/masked_quad.h"
#include "tools/render/frame_comparison.h"
#include "tools/render/reference_mesh.h"
#include "vxp/runtime/gl_context.h"

namespace vxp::test {
namespace {

// The quad seen head-on, filling most of the frame.
Camera quad_camera() { return looking_at({0.5, 0.5, 2.0}, {0.5, 0.5, 0.0}); }

// The pixel (column, row from the top) of the quad's point (x, y) in a size x size frame of quad_camera().
std::pair<int, int> pixel_of(double x, double y, int size) {
  const Camera camera = quad_camera();
  const glm::dmat4 view = view_rotation(camera) * glm::translate(glm::dmat4(1), -camera.eye);
  const glm::dvec4 clip =
      projection_matrix(camera, depth_range_for(camera, {{0.5, 0.5, 0.0}, 1.0}), 1.0) * view * glm::dvec4(x, y, 0, 1);
  const double nx = clip.x / clip.w, ny = clip.y / clip.w;
  return {static_cast<int>(std::floor((nx + 1) / 2 * size)), static_cast<int>(std::floor((1 - ny) / 2 * size))};
}

std::size_t covered(const FrameImages& f) {
  std::size_t n = 0;
  for (std::uint8_t c : f.coverage) n += c != 0;
  return n;
}

TEST(AlphaMaskReference, MeshAndSsbvbSilhouettesOfTheMaskedQuadAgree) {
#ifdef VXP_TEST_CARRIED_PACKAGES_ONLY
  GTEST_SKIP() << "reads a glTF file (and PNG), which the GPU bundle's gl-tests forward to modules it does not carry";
#endif
  const auto dir = scratch_dir();
  const TriangleSoup soup = import_mesh(write_masked_quad(dir, "masked", "MASK", -1, 0));
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
  // tests/voxelize/alpha_mask_test.cpp texture_alpha_unreliable_here(): known, not understood, in this build.
  if (soup.textures.empty()) GTEST_SKIP() << "the ASan build imported the quad without its texture";
#endif
#endif
  ASSERT_EQ(soup.textures.size(), 1u);
  constexpr std::uint32_t kLevel = 7;
  const auto package = converted_package("masked-quad", soup, kLevel);
  GlContext context;
  const MeshData masked = reference_mesh_of(soup);
  ASSERT_EQ(masked.texturing.size(), 1u);
  ASSERT_TRUE(masked.texturing[0].has_value());
  EXPECT_EQ(masked.texturing[0]->alpha_cutoff, 0.5f);
  MeshData unmasked = masked;  // the same texture, drawn everywhere
  unmasked.texturing[0]->alpha_cutoff = -1;
  constexpr int kSize = 160;
  const RenderSettings settings = test_settings(kSize, RenderMode::ssbvb, static_cast<int>(kLevel));
  const Camera camera = quad_camera();
  const FrameImages voxels = render_package(package, settings, camera);
  const FrameImages mesh = render_mesh(masked, settings, camera);
  const FrameImages plate = render_mesh(unmasked, settings, camera);
  const double cell = cell_size(package, kLevel);
  const FrameComparison with_mask = compare_frames(voxels, mesh, cell);
  const FrameComparison without_mask = compare_frames(voxels, plate, cell);
  std::printf(
      "[ measure  ] covered pixels: ssbvb %zu, masked mesh %zu, plate %zu; silhouette IoU %.4f with the mask, "
      "%.4f without\n",
      covered(voxels), covered(mesh), covered(plate), with_mask.silhouette_iou, without_mask.silhouette_iou);
  // A voxel is set where an opaque part touches it, so the voxels overhang each cut by up to a cell (a pixel and a
  // bit here): the silhouettes agree but for that band along the squares' edges.
  EXPECT_GE(with_mask.silhouette_iou, 0.9);
  EXPECT_LE(without_mask.silhouette_iou, 0.7);
  // The centre of every square: drawn by both where it is opaque, by neither where it is cut out.
  for (int sy = 0; sy < kSquares; ++sy)
    for (int sx = 0; sx < kSquares; ++sx) {
      const auto [px, py] = pixel_of((sx + 0.5) / kSquares, (sy + 0.5) / kSquares, kSize);
      const std::size_t i = std::size_t(py) * kSize + px;
      const bool opaque = !cut_out(sx, sy);
      EXPECT_EQ(mesh.coverage[i] != 0, opaque) << "mesh, square " << sx << ", " << sy;
      EXPECT_EQ(voxels.coverage[i] != 0, opaque) << "ssbvb, square " << sx << ", " << sy;
      EXPECT_NE(plate.coverage[i], 0) << "plate, square " << sx << ", " << sy;
    }
}

}  // namespace
}  // namespace vxp::test
