// vxp bench's quick preset on llvmpipe, checked against what it measures: each case rendered again here by a renderer
// of its own and compared with the source triangles rendered here (its error figures and counters must be those of
// that render), the figures against the mesh within the render suite's bounds, the summary and the ratios recomputed
// from the runs, CSV rows for every case. Times are never compared with a bound: only their order (min <= median <=
// max) and that the ratios are the quotients of the medians they name.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include "render_support.h"
#include "test_support.h"
#include "tests/voxelize/analytic_meshes.h"
#include "tools/bench/bench.h"
#include "tools/render/frame_comparison.h"
#include "tools/render/reference_mesh.h"
#include "vxp/formats/error.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/voxel_object.h"

using namespace vxp;

namespace {

// Every number anywhere in the document is finite.
void expect_all_finite(const nlohmann::json& j, const std::string& path) {
  if (j.is_number_float()) {
    EXPECT_TRUE(std::isfinite(j.get<double>())) << path;
  } else if (j.is_structured()) {
    for (const auto& [key, value] : j.items()) expect_all_finite(value, path + "/" + key);
  }
}

std::filesystem::path write_obj(const TriangleSoup& soup, const std::filesystem::path& path) {
  std::ofstream out(path);
  for (const auto& c : soup.corners) out << "v " << c[0] << ' ' << c[1] << ' ' << c[2] << '\n';
  for (std::size_t t = 0; t < soup.triangle_count(); ++t)
    out << "f " << 3 * t + 1 << ' ' << 3 * t + 2 << ' ' << 3 * t + 3 << '\n';
  return path;
}

// The camera of a bench view, from its name: "orbit YAW" at 20 degrees pitch, or the close-up (bench.h).
Camera view_camera(const std::string& name, const Sphere& bounds) {
  if (name == "close-up") return orbit_camera(bounds, 30, 20, 1.15);
  EXPECT_EQ(name.rfind("orbit ", 0), 0u) << name;
  return orbit_camera(bounds, std::stod(name.substr(6)), 20);
}

void expect_spread(const nlohmann::json& s, const std::string& what) {
  EXPECT_LE(s["min"].get<double>(), s["median"].get<double>()) << what;
  EXPECT_LE(s["median"].get<double>(), s["max"].get<double>()) << what;
  EXPECT_GE(s["min"].get<double>(), 0.0) << what;
}

}  // namespace

TEST(Bench, QuickPresetFiguresAreThoseOfARenderOfTheSameCaseAgainstTheMesh) {
  const TriangleSoup torus = test::torus(1.0, 0.3, 96, 32);
  const auto package = test::converted_package("torus", torus, 8);
  const auto dir = test::scratch_dir();
  const auto mesh_file = write_obj(torus, dir / "torus.obj");
  GlContext context;
  const BenchOptions options = BenchOptions::quick(package, mesh_file);
  ASSERT_EQ(options.levels.size(), 2u);
  const nlohmann::json bench = run_bench(options);

  const std::size_t views = options.orbit_views + (options.close_up ? 1 : 0);
  ASSERT_EQ(bench["runs"].size(), options.modes.size() * options.levels.size() * views * options.sizes.size());
  VoxelObject object(package);
  const MeshData mesh = load_reference_mesh(mesh_file);
  const auto [width, height] = options.sizes.front();
  std::map<std::pair<std::string, std::string>, std::map<std::uint32_t, double>> iou;  // mode, view -> level -> IoU
  for (const auto& run : bench["runs"]) {
    const std::string mode = run["mode"], view = run["view"];
    const auto level = run["level"].get<std::uint32_t>();
    SCOPED_TRACE(mode + " level " + std::to_string(level) + " " + view);
    EXPECT_EQ(run["size"], std::to_string(width) + "x" + std::to_string(height));
    EXPECT_EQ(run["voxels"].get<std::uint64_t>(),
              object.reader().find(pkg::SectionKind::lod_points, level)->item_count);

    // The same case, rendered and compared here.
    RenderSettings settings = test::test_settings(width, parse_render_mode(mode), int(level));
    settings.height = height;
    const Camera camera = view_camera(view, object.source_bounds());
    Scene scene;
    scene.voxels.push_back(&object);
    const test::RenderedFrame frame = test::render_scene(scene, settings, camera);
    const FrameImages reference = test::render_mesh(mesh, settings, camera);
    const FrameComparison c = compare_frames(frame.images, reference, object.cell_size_world(level));
    const auto& e = run["error"];
    EXPECT_DOUBLE_EQ(e["silhouette_iou"].get<double>(), c.silhouette_iou);
    EXPECT_DOUBLE_EQ(e["hole_percent"].get<double>(), 100 * c.hole_fraction);
    EXPECT_DOUBLE_EQ(e["depth_rms_voxels"].get<double>(), c.depth_error_rms);
    EXPECT_DOUBLE_EQ(e["depth_mean_voxels"].get<double>(), c.depth_error_mean);
    EXPECT_DOUBLE_EQ(e["normal_mean_degrees"].get<double>(), c.normal_error_mean);
    EXPECT_DOUBLE_EQ(e["normal_p95_degrees"].get<double>(), c.normal_error_p95);
    EXPECT_DOUBLE_EQ(e["psnr_db"].get<double>(), std::isfinite(c.colour_psnr) ? std::min(c.colour_psnr, 100.0) : 100.0);
    EXPECT_EQ(e["non_finite_values"].get<std::uint64_t>(), 0u);
    const auto& counts = run["counts"];
    EXPECT_EQ(counts["slots_filled"].get<std::uint64_t>(), frame.stats.slots_filled);
    EXPECT_EQ(counts["billboards"].get<std::uint64_t>(), frame.stats.billboards);
    EXPECT_EQ(counts["max_steps"].get<std::uint32_t>(), frame.stats.max_steps);
    EXPECT_DOUBLE_EQ(counts["mean_steps"].get<double>(), frame.stats.mean_steps);
    EXPECT_EQ(counts["pages_resident"].get<std::uint64_t>(), frame.stats.pages_resident);

    // Against the mesh: cells of level 7 and 8 are one to two pixels here, and the conservative rim around the
    // silhouette costs up to half a cell on each side (0.92 at level 7, 0.96 at level 8 when this was written; a finer
    // level is closer, checked below), no holes, depth within a cell on average.
    EXPECT_GE(c.silhouette_iou, 0.9);
    iou[{mode, view}][level] = c.silhouette_iou;
    EXPECT_LE(c.hole_fraction, 0.005);
    EXPECT_LE(c.depth_error_mean, 1.0);
    EXPECT_LE(c.normal_error_mean, 10.0);

    // Times: a spread per pass of the mode and for the frame, nothing compared with a bound.
    std::set<std::string> passes;
    for (const auto& [name, spread] : run["gpu_ms"].items()) {
      passes.insert(name);
      expect_spread(spread, name);
    }
    for (const auto& [name, ms] : frame.stats.gpu_ms) EXPECT_TRUE(passes.count(name)) << name << " not reported";
    expect_spread(run["frame_gpu_ms"], "frame_gpu_ms");
    expect_spread(run["cpu_ms"], "cpu_ms");
  }

  for (const auto& [key, by_level] : iou) {
    ASSERT_EQ(by_level.size(), 2u);
    EXPECT_GT(by_level.rbegin()->second, by_level.begin()->second) << key.first << " " << key.second;
  }

  // The summary: per mode x level x size, the median over the views of each run's median frame time.
  std::map<std::pair<std::string, std::uint32_t>, std::vector<double>> frame_ms;
  for (const auto& run : bench["runs"])
    frame_ms[{run["mode"], run["level"]}].push_back(run["frame_gpu_ms"]["median"].get<double>());
  ASSERT_EQ(bench["summary"].size(), frame_ms.size());
  std::map<std::pair<std::string, std::uint32_t>, double> summary_ms;
  for (const auto& s : bench["summary"]) {
    auto values = frame_ms[{s["mode"], s["level"]}];
    std::sort(values.begin(), values.end());
    const double median =
        values.size() % 2 ? values[values.size() / 2] : (values[values.size() / 2 - 1] + values[values.size() / 2]) / 2;
    EXPECT_DOUBLE_EQ(s["frame_gpu_ms"].get<double>(), median) << s.dump();
    summary_ms[{s["mode"], s["level"]}] = median;
  }
  // The ratios are the quotients of those medians.
  ASSERT_EQ(bench["ratios"].size(), options.levels.size());
  for (const auto& r : bench["ratios"]) {
    const auto level = r["level"].get<std::uint32_t>();
    for (const char* other : {"raytrace", "points"}) {
      const double quotient = summary_ms[std::make_pair(std::string("ssbvb"), level)] /
                              summary_ms[std::make_pair(std::string(other), level)];
      EXPECT_NEAR(r[std::string("ssbvb_over_") + other].get<double>(), quotient, 1e-9 * quotient) << r.dump();
    }
  }
  EXPECT_FALSE(bench["machine"]["gl_renderer"].get<std::string>().empty());
  expect_all_finite(bench, "");

  const auto csv = dir / "csv";
  write_bench_csv(bench, csv);
  std::ifstream runs(csv / "runs.csv");
  std::size_t lines = 0;
  for (std::string line; std::getline(runs, line);) ++lines;
  EXPECT_EQ(lines, bench["runs"].size() + 1);
}

TEST(Bench, ALevelThePackageDoesNotStoreIsAUsageError) {
  const TriangleSoup torus = test::torus(1.0, 0.3, 96, 32);
  const auto package = test::converted_package("torus", torus, 8);
  const auto mesh = write_obj(torus, test::scratch_dir() / "torus.obj");
  GlContext context;
  BenchOptions options = BenchOptions::quick(package, mesh);
  options.levels = {12};
  try {
    run_bench(options);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::usage);
    EXPECT_NE(std::string(e.what()).find("no level 12"), std::string::npos) << e.what();
  }
}
