// vxp bench's quick preset on llvmpipe: every figure present and finite, ratios from the same run, CSV rows
// for every case. Never a time against a bound: only that each was measured.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "render_support.h"
#include "test_support.h"
#include "tests/voxelize/analytic_meshes.h"
#include "tools/bench/bench.h"
#include "vxp/formats/error.h"
#include "vxp/runtime/gl_context.h"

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

}  // namespace

TEST(Bench, QuickPresetMeasuresEveryModeLevelAndViewWithFiniteFigures) {
  const TriangleSoup torus = test::torus(1.0, 0.3, 96, 32);
  const auto package = test::converted_package("torus", torus, 8);
  const auto dir = test::scratch_dir();
  const auto mesh = write_obj(torus, dir / "torus.obj");
  GlContext context;
  const BenchOptions options = BenchOptions::quick(package, mesh);
  ASSERT_EQ(options.levels.size(), 2u);
  const nlohmann::json bench = run_bench(options);

  const std::size_t views = options.orbit_views + (options.close_up ? 1 : 0);
  ASSERT_EQ(bench["runs"].size(), options.modes.size() * options.levels.size() * views * options.sizes.size());
  for (const auto& run : bench["runs"]) {
    SCOPED_TRACE(run["mode"].get<std::string>() + " level " + std::to_string(run["level"].get<int>()));
    EXPECT_GT(run["frame_gpu_ms"]["median"].get<double>(), 0.0);
    EXPECT_LE(run["frame_gpu_ms"]["min"].get<double>(), run["frame_gpu_ms"]["median"].get<double>());
    EXPECT_GT(run["cpu_ms"]["median"].get<double>(), 0.0);
    EXPECT_GT(run["voxels"].get<std::uint64_t>(), 0u);
    for (const char* figure :
         {"silhouette_iou", "hole_percent", "depth_rms_voxels", "normal_mean_degrees", "normal_p95_degrees", "psnr_db"})
      EXPECT_TRUE(run["error"].contains(figure)) << figure;
    EXPECT_GT(run["error"]["silhouette_iou"].get<double>(), 0.8);
    EXPECT_EQ(run["error"]["non_finite_values"].get<std::uint64_t>(), 0u);
    EXPECT_FALSE(run["gpu_ms"].empty());
    if (run["mode"] == "ssbvb") {
      EXPECT_TRUE(run["gpu_ms"].contains("filter"));
      EXPECT_GT(run["counts"]["slots_filled"].get<std::uint64_t>(), 0u);
    }
  }
  EXPECT_EQ(bench["summary"].size(), options.modes.size() * options.levels.size() * options.sizes.size());
  ASSERT_EQ(bench["ratios"].size(), options.levels.size());
  for (const auto& r : bench["ratios"]) {
    EXPECT_GT(r["ssbvb_over_raytrace"].get<double>(), 0.0);
    EXPECT_GT(r["ssbvb_over_points"].get<double>(), 0.0);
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
