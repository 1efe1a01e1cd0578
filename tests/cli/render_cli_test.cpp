// `vxp render` as a user runs it: the images it writes (read back with OpenImageIO), its JSON report, its modes,
// and its exit codes and messages on bad options and bad packages. Every package is made by the binary itself
// (`vxp convert`) from a box mesh written into the test's scratch folder.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "test_support.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_reader.h"

namespace {

namespace fs = std::filesystem;

using vxp::test::CommandResult;

CommandResult vxp_run(const std::string& args) { return vxp::test::run_command(std::string(VXP_BINARY) + " " + args); }

// Appended rather than "'" + ...: GCC 12 warns wrongly (a -Wrestrict false positive) where that concatenation
// is inlined.
std::string quoted(const fs::path& path) {
  std::string text = "'";
  text += path.string();
  text += "'";
  return text;
}

// A closed box, 2 x 1.2 x 0.6 centred on the origin (not a cube, so a turntable's frames differ).
fs::path write_box_obj(const fs::path& dir) {
  const auto path = dir / "box.obj";
  std::ofstream out(path);
  out << "v -1 -0.6 -0.3\nv 1 -0.6 -0.3\nv -1 0.6 -0.3\nv 1 0.6 -0.3\n"
         "v -1 -0.6 0.3\nv 1 -0.6 0.3\nv -1 0.6 0.3\nv 1 0.6 0.3\n"
         "f 1 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5\nf 3 7 4\nf 4 7 8\nf 1 5 3\nf 3 5 7\nf 2 4 6\nf 4 8 6\n";
  return path;
}

// Each test gets a scratch folder holding box.obj and box.vxp (level 6) made by `vxp convert`.
class RenderCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = vxp::test::scratch_dir();
    mesh_ = write_box_obj(dir_);
    package_ = dir_ / "box.vxp";
    // A coarse proxy keeps the conversion quick; the proxy still encloses the voxels.
    const CommandResult convert =
        vxp_run("convert -q " + quoted(mesh_) + " -o " + quoted(package_) + " --level 6 --proxy-level 4");
    ASSERT_EQ(convert.exit_code, 0) << convert.err;
    ASSERT_TRUE(fs::exists(package_));
    inputs_ = files_in_dir();
  }

  // `vxp render PACKAGE ARGS`.
  CommandResult render(const std::string& args) const { return vxp_run("render " + quoted(package_) + " " + args); }

  std::set<std::string> files_in_dir() const {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) names.insert(entry.path().filename().string());
    return names;
  }
  // Whatever a command left in the scratch folder beyond the inputs (images, temporaries).
  std::vector<std::string> new_files() const {
    std::vector<std::string> extra;
    for (const auto& name : files_in_dir())
      if (!inputs_.count(name)) extra.push_back(name);
    return extra;
  }

  fs::path dir_, mesh_, package_;
  std::set<std::string> inputs_;
};

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<std::string> channel_names;
  std::vector<float> pixels;        // width * height * channels, as OIIO converts them (uint8 -> [0,1])
  std::vector<std::uint8_t> bytes;  // the same read as uint8 (PNG only)
  std::string format;               // the file's pixel type, e.g. "uint8"

  float at(int x, int y, int c) const { return pixels[(std::size_t(y) * width + x) * channels + c]; }
  std::uint8_t byte_at(int x, int y, int c) const { return bytes[(std::size_t(y) * width + x) * channels + c]; }
  int channel(const std::string& name) const {
    const auto it = std::find(channel_names.begin(), channel_names.end(), name);
    return it == channel_names.end() ? -1 : static_cast<int>(it - channel_names.begin());
  }
};

// Reads an image through OpenImageIO; ok is false (with the reason in error) when it cannot.
bool read_image(const fs::path& path, Image& image, std::string& error, bool as_bytes = false) {
  // Keep PNG colour as stored: OIIO would otherwise premultiply it by alpha on reading.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto input = OIIO::ImageInput::open(path.string(), &config);
  if (!input) {
    error = OIIO::geterror();
    return false;
  }
  const OIIO::ImageSpec& spec = input->spec();
  image.width = spec.width;
  image.height = spec.height;
  image.channels = spec.nchannels;
  image.channel_names = spec.channelnames;
  image.format = spec.format.c_str();
  image.pixels.resize(std::size_t(spec.width) * spec.height * spec.nchannels);
  bool ok = input->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data());
  if (ok && as_bytes) {
    image.bytes.resize(image.pixels.size());
    ok = input->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, image.bytes.data());
  }
  if (!ok) error = input->geterror();
  input->close();
  return ok;
}

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const auto& n : names) text += n + " ";
  return text;
}

}  // namespace

TEST_F(RenderCli, WritesAnRgbaPngOfTheRequestedSizeWithTransparentBackgroundAndOpaqueObject) {
  const fs::path out = dir_ / "out.png";
  const CommandResult run = render("-o " + quoted(out) + " --size 96x64");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find(out.string()), std::string::npos) << run.err;
  Image image;
  std::string error;
  ASSERT_TRUE(read_image(out, image, error, true)) << error;
  EXPECT_EQ(image.width, 96);
  EXPECT_EQ(image.height, 64);
  ASSERT_EQ(image.channels, 4);
  EXPECT_EQ(image.format, "uint8");
  for (auto [x, y] : {std::pair{0, 0}, {95, 0}, {0, 63}, {95, 63}})
    EXPECT_EQ(image.byte_at(x, y, 3), 0) << "corner " << x << "," << y;
  EXPECT_EQ(image.byte_at(48, 32, 3), 255) << "centre";
}

TEST_F(RenderCli, BackgroundOptionGivesThatSrgbColourWithZeroAlpha) {
  const fs::path out = dir_ / "bg.png";
  const CommandResult run = render("-o " + quoted(out) + " --size 96x64 --background 0.2,0.4,0.6");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  Image image;
  std::string error;
  ASSERT_TRUE(read_image(out, image, error, true)) << error;
  ASSERT_EQ(image.channels, 4);
  const int expected[3] = {51, 102, 153};  // 0.2, 0.4, 0.6 of 255
  for (auto [x, y] : {std::pair{0, 0}, {95, 0}, {0, 63}, {95, 63}}) {
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(int(image.byte_at(x, y, c)), expected[c], 1) << "pixel " << x << "," << y << " channel " << c;
    EXPECT_EQ(image.byte_at(x, y, 3), 0) << "pixel " << x << "," << y;
  }
  // The object is drawn over it, not in the background colour.
  EXPECT_EQ(image.byte_at(48, 32, 3), 255);
}

TEST_F(RenderCli, AuxWritesAnExrWithDepthNormalAlbedoAndCoverage) {
  const fs::path out = dir_ / "out.png", aux = dir_ / "out.exr";
  const CommandResult run = render("-o " + quoted(out) + " --aux " + quoted(aux) + " --size 96x64");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(fs::exists(out));
  Image image;
  std::string error;
  ASSERT_TRUE(read_image(aux, image, error)) << error;
  EXPECT_EQ(image.width, 96);
  EXPECT_EQ(image.height, 64);
  // EXR stores channels by name; check the set, then look each up by name.
  std::vector<std::string> names = image.channel_names;
  std::sort(names.begin(), names.end());
  std::vector<std::string> expected{"Z", "N.X", "N.Y", "N.Z", "albedo.R", "albedo.G", "albedo.B", "coverage"};
  std::sort(expected.begin(), expected.end());
  ASSERT_EQ(names, expected) << joined(image.channel_names);

  const int z = image.channel("Z"), coverage = image.channel("coverage");
  const int n[3] = {image.channel("N.X"), image.channel("N.Y"), image.channel("N.Z")};
  EXPECT_EQ(image.at(48, 32, coverage), 2.0f) << "centre: a voxel";
  EXPECT_GT(image.at(48, 32, z), 0.0f) << "centre depth";
  EXPECT_EQ(image.at(0, 0, coverage), 0.0f) << "corner: nothing";
  EXPECT_EQ(image.at(0, 0, z), 0.0f) << "corner depth";
  int covered = 0, not_unit = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      if (image.at(x, y, coverage) == 0.0f) continue;
      ++covered;
      const double len = std::sqrt(double(image.at(x, y, n[0])) * image.at(x, y, n[0]) +
                                   double(image.at(x, y, n[1])) * image.at(x, y, n[1]) +
                                   double(image.at(x, y, n[2])) * image.at(x, y, n[2]));
      if (std::abs(len - 1.0) > 1e-2) {
        if (not_unit < 5) ADD_FAILURE() << "normal at " << x << "," << y << " has length " << len;
        ++not_unit;
      }
    }
  EXPECT_GT(covered, 96 * 64 / 20);
  EXPECT_EQ(not_unit, 0);
}

namespace {

// The one frame of a `--json` run's report; a failure (and null) when the command failed or printed no frame.
nlohmann::json only_frame(const CommandResult& run) {
  EXPECT_EQ(run.exit_code, 0) << run.err;
  nlohmann::json report;
  try {
    report = nlohmann::json::parse(run.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not JSON: " << e.what() << "\n" << run.out;
    return nullptr;
  }
  if (!report.contains("frames") || report["frames"].size() != 1) {
    ADD_FAILURE() << "not one frame: " << run.out;
    return nullptr;
  }
  return report["frames"][0];
}

using Vec3 = std::array<double, 3>;
Vec3 operator-(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 operator+(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3 operator*(double s, const Vec3& a) { return {s * a[0], s * a[1], s * a[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec3 normalized(const Vec3& a) { return (1 / std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])) * a; }

// The voxels of `level` that a frame shows, found from its aux EXR and the package's points alone (not from the
// renderer's counters). A covered pixel's ray from `eye` towards `target` (up +Y, a vertical field of view of
// `fov_degrees`), followed to the pixel's linear depth, ends inside the voxel its SSBVB slot holds or on that cube's
// boundary (the billboard writes where the ray crosses the voxel's surface element, kept inside the cube). Just before
// that point the ray is inside the voxel, or, where the point is the cube's entry, in the empty cell in front of it
// (the slot holds the ray's first voxel); then just after it is inside.
std::set<std::array<long, 3>> voxels_seen(const Image& aux, const Vec3& eye, const Vec3& target, double fov_degrees,
                                          const fs::path& package, std::uint32_t level) {
  const vxp::PackageReader reader(package);
  const vxp::GridTransform grid = vxp::read_metadata(reader).grid;
  std::set<std::array<long, 3>> occupied;
  for (const auto& p : vxp::read_lod_points(reader, level)) occupied.insert({long(p.x), long(p.y), long(p.z)});
  const Vec3 forward = normalized(target - eye), right = normalized(cross(forward, {0, 1, 0})),
             up = cross(right, forward);
  const double tan_half = std::tan(fov_degrees * M_PI / 360), aspect = double(aux.width) / aux.height;
  const Vec3 origin{grid.origin[0], grid.origin[1], grid.origin[2]};
  const double cell = grid.voxel_size * std::ldexp(1.0, int(grid.finest_level - level));
  auto cell_at = [&](const Vec3& p) {
    const Vec3 v = (1 / cell) * (p - origin);
    return std::array<long, 3>{long(std::floor(v[0])), long(std::floor(v[1])), long(std::floor(v[2]))};
  };
  const int z = aux.channel("Z"), coverage = aux.channel("coverage");
  std::set<std::array<long, 3>> seen;
  for (int y = 0; y < aux.height; ++y)
    for (int x = 0; x < aux.width; ++x) {
      if (aux.at(x, y, coverage) != 2.0f) continue;
      const double sx = ((x + 0.5) / aux.width * 2 - 1) * tan_half * aspect,
                   sy = (1 - (y + 0.5) / aux.height * 2) * tan_half;
      const Vec3 ray = sx * right + sy * up + forward;  // one unit along the view axis per unit of depth
      const Vec3 hit = eye + aux.at(x, y, z) * ray, step = (0.01 * cell) * normalized(ray);
      const auto before = cell_at(hit - step);
      const auto after = cell_at(hit + step);
      if (occupied.count(before) || occupied.count(after)) {
        seen.insert(occupied.count(before) ? before : after);
        continue;
      }
      // A ray that only grazes an edge of the cube (which the renderer enlarges by a thousandth of a cell): the
      // occupied cell nearest to the point.
      const Vec3 v = (1 / cell) * (hit - origin);
      double best = 1e9;
      std::array<long, 3> nearest{};
      for (long dz = -1; dz <= 1; ++dz)
        for (long dy = -1; dy <= 1; ++dy)
          for (long dx = -1; dx <= 1; ++dx) {
            const std::array<long, 3> c{before[0] + dx, before[1] + dy, before[2] + dz};
            if (!occupied.count(c)) continue;
            double d = 0;
            for (int a = 0; a < 3; ++a) d += std::pow(std::max({0.0, c[a] - v[a], v[a] - (c[a] + 1)}), 2);
            if (d < best) best = d, nearest = c;
          }
      EXPECT_LT(best, 1e-4) << "pixel " << x << "," << y << " lies in no voxel";
      seen.insert(nearest);
    }
  return seen;
}

}  // namespace

// The counters of a frame against what the image itself shows: an SSBVB slot for every voxel pixel (a pixel belongs
// to the voxel its own slot holds), one billboard for each distinct voxel of the filled slots (the filter appends
// each once), and one for each filled slot when every slot is drawn (--billboards all, the paper's W x H draw).
TEST_F(RenderCli, JsonStatsCountASlotForEveryVoxelPixelAndABillboardForEveryDistinctVoxel) {
  // Level 4: cells of about 3 pixels, so that the distinct voxels are far fewer than the pixels.
  const Vec3 eye{1, 0.5, 4}, target{0, 0, 0};
  const std::string view = " --eye 1,0.5,4 --target 0,0,0 --lod 4 --size 96x64";
  for (const std::string billboards : {"filled", "all"}) {
    SCOPED_TRACE(billboards);
    const fs::path out = dir_ / "out.png", aux = dir_ / "out.exr";
    const nlohmann::json frame = only_frame(
        render("--json --stats --billboards " + billboards + " -o " + quoted(out) + " --aux " + quoted(aux) + view));
    ASSERT_TRUE(frame.contains("stats")) << frame.dump();
    const auto& stats = frame["stats"];
    EXPECT_EQ(frame["image"], out.string());
    EXPECT_EQ(stats["level"].get<int>(), 4);
    EXPECT_EQ(stats["instances_drawn"].get<int>(), 1);
    Image image;
    std::string error;
    ASSERT_TRUE(read_image(aux, image, error)) << error;
    std::uint64_t voxel_pixels = 0;
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x) voxel_pixels += image.at(x, y, image.channel("coverage")) == 2.0f;
    ASSERT_GT(voxel_pixels, 96u * 64 / 10);
    EXPECT_EQ(stats["slots_filled"].get<std::uint64_t>(), voxel_pixels);
    EXPECT_GE(stats["filter_pixels"].get<std::uint64_t>(), voxel_pixels);
    const std::uint64_t voxels = voxels_seen(image, eye, target, 40, package_, 4).size();
    EXPECT_LT(voxels, voxel_pixels / 4);
    EXPECT_EQ(stats["billboards"].get<std::uint64_t>(), billboards == "filled" ? voxels : voxel_pixels);
  }
}

// --pass-timing finish times each pass between two glFinish calls. A time never decides alone here: each pass is
// compared with itself over a change of its own work of 25 times or more (or from none), with margins (2x to 4x,
// medians of four frames) that noise on a shared machine stays within and a broken timer does not: a constant, a
// zero, the frame's time, the time since the frame began, a pass's time under another's name.
TEST_F(RenderCli, FinishTimedPassesEachGrowWithTheirPassesWork) {
  auto passes = [&](const std::string& args) {
    const fs::path out = dir_ / "t.png";
    const nlohmann::json frame = only_frame(
        render("--json --stats --pass-timing finish --repeat 5 --eye 0,0.2,1.2 " + args + " -o " + quoted(out)));
    if (frame.is_null()) return nlohmann::json::object();
    nlohmann::json stats = frame["stats"];
    double sum = 0;
    for (const auto& [name, ms] : stats["gpu_ms"].items()) sum += ms.get<double>();
    // The frame's own wall time, measured apart from the passes, holds them all (each time is a median over the
    // repeats, so the medians' sum may pass the frame's median a little; a timer that counted from the frame's start
    // would give about three times the frame).
    EXPECT_LE(sum, 1.25 * stats["cpu_ms"].get<double>()) << args << ": " << stats.dump();
    return stats;
  };
  const char* const all_passes[] = {"clear", "proxy", "filter", "billboards", "smooth", "shade"};
  // The same view at 25 times the pixels: every pass but the billboards' quads (one per voxel, about as many) has 25
  // times the work; the billboards' fragments are 25 times as many.
  const nlohmann::json small = passes("--size 64x48"), large = passes("--size 320x240");
  ASSERT_TRUE(small.contains("gpu_ms") && large.contains("gpu_ms"));
  for (const char* pass : all_passes) {
    ASSERT_TRUE(small["gpu_ms"].contains(pass) && large["gpu_ms"].contains(pass)) << pass << ": " << small.dump();
    EXPECT_GT(large["gpu_ms"][pass].get<double>(), 2 * small["gpu_ms"][pass].get<double>())
        << pass << ": 64x48 " << small["gpu_ms"].dump() << ", 320x240 " << large["gpu_ms"].dump();
  }
  EXPECT_EQ(large["slots_filled"].get<std::uint64_t>(), 25 * small["slots_filled"].get<std::uint64_t>());
  // The billboards pass alone: every slot drawn against the filled slots' voxels, counted (not timed: a pass's time
  // also holds fixed costs, per tile and per draw, that no test should weigh against noise).
  const nlohmann::json filled = passes("--size 160x120"), every_slot = passes("--size 160x120 --billboards all");
  ASSERT_TRUE(filled.contains("gpu_ms") && every_slot.contains("gpu_ms"));
  EXPECT_GT(every_slot["billboards"].get<double>(), 20 * filled["billboards"].get<double>());
}

// --gpu-budget: every frame reports its streaming counters; the lookup pages resident at the end are the
// coarsest level's, loaded whole, and those uploaded since less those evicted; the budget holds.
TEST_F(RenderCli, GpuBudgetReportsStreamingCountersThatAddUp) {
  const fs::path out = dir_ / "s.png";
  const CommandResult run = render("--json --stats --gpu-budget 64 --upload-budget 0.25 --lod 6 --frames 4 -o " +
                                   quoted(out) + " --size 96x64");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  nlohmann::json report;
  ASSERT_NO_THROW(report = nlohmann::json::parse(run.out)) << run.out;
  ASSERT_EQ(report["frames"].size(), 4u) << run.out;
  std::uint64_t requested = 0, uploaded = 0, evicted = 0;
  for (const auto& frame : report["frames"]) {
    const auto& s = frame["stats"]["streaming"];
    ASSERT_TRUE(s.is_object()) << run.out;
    for (const char* key :
         {"budget_bytes", "resident_bytes", "requested", "uploaded", "evicted", "pages_requested", "pages_uploaded",
          "pages_evicted", "pages_resident", "bytes_uploaded", "pending", "pending_in_view", "instances_standing_in"})
      ASSERT_TRUE(s.contains(key) && s[key].is_number_integer()) << key << ": " << s.dump();
    EXPECT_EQ(s["budget_bytes"].get<std::uint64_t>(), 64u << 20);
    EXPECT_LE(s["resident_bytes"].get<std::uint64_t>(), 64u << 20);
    requested += s["pages_requested"].get<std::uint64_t>();
    uploaded += s["pages_uploaded"].get<std::uint64_t>();
    evicted += s["pages_evicted"].get<std::uint64_t>();
    EXPECT_EQ(s["pages_resident"].get<std::uint64_t>(), 1 + uploaded - evicted) << "the coarsest level has one page";
  }
  EXPECT_GT(requested, 0u);
  EXPECT_GT(uploaded, 0u);
}

TEST_F(RenderCli, FramesWritesANumberedTurntableOfDifferentImages) {
  const fs::path out = dir_ / "t.png";
  const CommandResult run = render("-o " + quoted(out) + " --size 96x64 --frames 3");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_FALSE(fs::exists(out)) << "the unnumbered name is not written";
  std::vector<Image> frames(3);
  for (int f = 0; f < 3; ++f) {
    const fs::path path = dir_ / ("t_000" + std::to_string(f) + ".png");
    std::string error;
    ASSERT_TRUE(read_image(path, frames[f], error, true)) << path << ": " << error;
    EXPECT_EQ(frames[f].width, 96);
    EXPECT_EQ(frames[f].height, 64);
  }
  EXPECT_FALSE(fs::exists(dir_ / "t_0003.png"));
  EXPECT_NE(frames[0].bytes, frames[1].bytes);
  EXPECT_NE(frames[1].bytes, frames[2].bytes);
  EXPECT_NE(frames[0].bytes, frames[2].bytes);
}

namespace {
// The share of pixels with alpha 255.
double opaque_share(const Image& image) {
  int opaque = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) opaque += image.byte_at(x, y, 3) == 255;
  return double(opaque) / (image.width * image.height);
}
}  // namespace

TEST_F(RenderCli, MeshRaytraceAndPointsModesRenderTheObject) {
  for (const std::string mode : {"mesh", "raytrace", "points"}) {
    const fs::path out = dir_ / (mode + ".png");
    const std::string extra = mode == "mesh" ? " --reference " + quoted(mesh_) : "";
    const CommandResult run = render("--mode " + mode + extra + " -o " + quoted(out) + " --size 96x64");
    EXPECT_EQ(run.exit_code, 0) << mode << ": " << run.err;
    Image image;
    std::string error;
    if (!read_image(out, image, error, true)) {
      ADD_FAILURE() << mode << ": " << error;
      continue;
    }
    ASSERT_EQ(image.channels, 4) << mode;
    EXPECT_GT(opaque_share(image), 0.05) << mode;
    EXPECT_EQ(image.byte_at(0, 0, 3), 0) << mode << ": corner";
  }
}

// A UV sphere of radius 1 about the origin, 48 x 24 quads (the box's shared corners would give the reference mesh
// averaged normals far from its faces').
fs::path write_sphere_obj(const fs::path& dir) {
  const auto path = dir / "sphere.obj";
  std::ofstream out(path);
  const int around = 48, down = 24;
  for (int j = 0; j <= down; ++j)
    for (int i = 0; i < around; ++i) {
      const double theta = M_PI * j / down, phi = 2 * M_PI * i / around;
      out << "v " << std::sin(theta) * std::cos(phi) << ' ' << std::cos(theta) << ' ' << std::sin(theta) * std::sin(phi)
          << '\n';
    }
  for (int j = 0; j < down; ++j)
    for (int i = 0; i < around; ++i)
      out << "f " << j * around + i + 1 << ' ' << j * around + (i + 1) % around + 1 << ' '
          << (j + 1) * around + (i + 1) % around + 1 << ' ' << (j + 1) * around + i + 1 << '\n';
  return path;
}

// What the C++ suite asserts of an SSBVB frame against its source triangles (ReferenceAccuracy in
// tests/render/reference_accuracy_test.cpp: a sphere at level 9, cells well under a pixel), here through `vxp convert`
// and `vxp render --reference --compare`.
TEST_F(RenderCli, CompareAgainstTheReferenceMeetsTheRenderSuitesBounds) {
  const fs::path mesh = write_sphere_obj(dir_), package = dir_ / "sphere.vxp", out = dir_ / "out.png";
  const CommandResult convert = vxp_run("convert -q " + quoted(mesh) + " -o " + quoted(package) + " --level 9");
  ASSERT_EQ(convert.exit_code, 0) << convert.err;
  const nlohmann::json frame = only_frame(vxp_run("render " + quoted(package) + " --json --reference " + quoted(mesh) +
                                                  " --compare --lod 9 -o " + quoted(out) + " --size 160x160"));
  ASSERT_TRUE(frame.contains("comparison")) << frame.dump();
  const auto& c = frame["comparison"];
  SCOPED_TRACE(c.dump());
  EXPECT_GE(c["silhouette_iou"].get<double>(), 0.98);
  EXPECT_LE(c["hole_fraction"].get<double>(), 0.005);
  EXPECT_GT(c["interior_pixels"].get<std::uint64_t>(), 1000u);
  EXPECT_LE(c["depth_error_cells"]["mean"].get<double>(), 1.0);
  EXPECT_LE(c["depth_error_cells"]["p95"].get<double>(), 3.0);
  EXPECT_LE(c["normal_error_degrees"]["mean"].get<double>(), 10.0);
  EXPECT_EQ(c["non_finite_values"].get<std::uint64_t>(), 0u);
}

TEST_F(RenderCli, BadOptionValuesAreUsageErrorsNamingTheOptionAndLeaveNoImage) {
  struct Case {
    std::string args, named;
  };
  const Case cases[] = {
      {"--size 0x10", "--size"},      {"--size abc", "--size"},
      {"--mode foo", "--mode"},       {"--lookup dense", "--lookup"},
      {"--lod 99", "--lod"},          {"--camera orbit:1", "--camera"},
      {"--mode mesh", "--reference"}, {"--pass-timing soon", "--pass-timing"},
  };
  for (const Case& c : cases) {
    const fs::path out = dir_ / "out.png";
    // A bad --size replaces the usual one (an option given twice is a different error).
    const std::string size = c.args.rfind("--size", 0) == 0 ? "" : " --size 96x64";
    const CommandResult run = render(c.args + " -o " + quoted(out) + size);
    EXPECT_EQ(run.exit_code, 1) << c.args << ": " << run.err;
    EXPECT_NE(run.err.find(c.named), std::string::npos) << c.args << ": " << run.err;
    EXPECT_EQ(new_files(), std::vector<std::string>{}) << c.args;
    for (const auto& name : new_files()) fs::remove(dir_ / name);
  }
}

TEST_F(RenderCli, AMissingPackageIsBadInputNamingTheFile) {
  const fs::path missing = dir_ / "nothing.vxp", out = dir_ / "out.png";
  const CommandResult run = vxp_run("render " + quoted(missing) + " -o " + quoted(out) + " --size 96x64");
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find(missing.string()), std::string::npos) << run.err;
  EXPECT_EQ(new_files(), std::vector<std::string>{});
}

TEST_F(RenderCli, ACorruptedPackageIsBadInputAndLeavesNoImage) {
  auto bytes = vxp::test::read_file(package_);
  // 16 bytes of the metadata section, which every render reads (the middle of the file may be a section that
  // this view never reads, such as another level's proxy).
  const vxp::SectionInfo metadata = *vxp::PackageReader(package_).find(vxp::pkg::SectionKind::metadata);
  ASSERT_GE(metadata.stored_size, 16u);
  for (std::size_t i = metadata.offset; i < metadata.offset + 16; ++i) bytes[i] ^= std::byte{0xff};
  const fs::path bad = dir_ / "bad.vxp", out = dir_ / "out.png";
  vxp::test::write_file(bad, bytes);
  inputs_ = files_in_dir();
  const CommandResult run = vxp_run("render " + quoted(bad) + " -o " + quoted(out) + " --size 96x64");
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("bad.vxp"), std::string::npos) << run.err;
  EXPECT_EQ(new_files(), std::vector<std::string>{});
}

TEST_F(RenderCli, AnUnknownImageExtensionIsAUsageErrorAndLeavesNoImage) {
  const CommandResult run = render("-o " + quoted(dir_ / "out.bmp") + " --size 96x64");
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_NE(run.err.find("out.bmp"), std::string::npos) << run.err;
  EXPECT_EQ(new_files(), std::vector<std::string>{});
}

TEST_F(RenderCli, AnAuxFileThatIsNotExrIsAUsageErrorAndLeavesNoImage) {
  const CommandResult run =
      render("-o " + quoted(dir_ / "out.png") + " --aux " + quoted(dir_ / "aux.png") + " --size 96x64");
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_NE(run.err.find("--aux"), std::string::npos) << run.err;
  EXPECT_EQ(new_files(), std::vector<std::string>{});
}

TEST_F(RenderCli, AnUnwritableAuxPathIsAnEnvironmentErrorAndLeavesNoImage) {
  const CommandResult run = render("-o " + quoted(dir_ / "out.png") + " --aux " +
                                   quoted(dir_ / "no-such-folder" / "aux.exr") + " --size 96x64");
  EXPECT_EQ(run.exit_code, 3) << run.err;
  EXPECT_NE(run.err.find("aux.exr"), std::string::npos) << run.err;
  EXPECT_EQ(new_files(), std::vector<std::string>{});
}

TEST_F(RenderCli, HelpListsTheLookupAndSmoothingOptions) {
  const CommandResult run = vxp_run("render --help");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("--lookup"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("--smooth-max"), std::string::npos) << run.out;
}

// --smooth-max is MaxI of Eq. 1 (the tap spacing up close) and --smooth-min-dist its MinDist: read from the aux EXR's
// normals of a sphere, 0 leaves them as --smooth off does, a larger MaxI moves them further, and far away (taps a
// fraction of a pixel apart) a MinDist beyond the camera brings the full spacing back.
TEST_F(RenderCli, SmoothMaxAndSmoothMinDistSetTheTapSpacingOfEquationOne) {
  const fs::path mesh = write_sphere_obj(dir_), package = dir_ / "sphere.vxp";
  const CommandResult convert = vxp_run("convert -q " + quoted(mesh) + " -o " + quoted(package) + " --level 6");
  ASSERT_EQ(convert.exit_code, 0) << convert.err;
  auto normals = [&](const std::string& args) {
    const fs::path out = dir_ / "n.png", aux = dir_ / "n.exr";
    const CommandResult run = vxp_run("render " + quoted(package) + " --lod 6 --size 96x96 -o " + quoted(out) +
                                      " --aux " + quoted(aux) + " " + args);
    EXPECT_EQ(run.exit_code, 0) << args << ": " << run.err;
    Image image;
    std::string error;
    EXPECT_TRUE(read_image(aux, image, error)) << error;
    return image;
  };
  // The mean angle between two renders' normals over the voxel pixels, degrees.
  auto moved = [](const Image& a, const Image& b) {
    const int n[3] = {a.channel("N.X"), a.channel("N.Y"), a.channel("N.Z")}, coverage = a.channel("coverage");
    double sum = 0;
    int pixels = 0;
    for (int y = 0; y < a.height; ++y)
      for (int x = 0; x < a.width; ++x) {
        if (a.at(x, y, coverage) != 2.0f || b.at(x, y, coverage) != 2.0f) continue;
        double dot = 0, aa = 0, bb = 0;  // half floats: lengths 1 to about 1e-3
        for (int c = 0; c < 3; ++c) {
          dot += double(a.at(x, y, n[c])) * b.at(x, y, n[c]);
          aa += double(a.at(x, y, n[c])) * a.at(x, y, n[c]);
          bb += double(b.at(x, y, n[c])) * b.at(x, y, n[c]);
        }
        sum += std::acos(std::clamp(dot / std::sqrt(aa * bb), -1.0, 1.0)) * 180 / M_PI;
        ++pixels;
      }
    EXPECT_GT(pixels, 300);
    return sum / std::max(pixels, 1);
  };
  const std::string near = "--eye 0,0,2.2 --target 0,0,0", far = "--eye 0,0,12 --target 0,0,0";
  const Image raw = normals(near + " --smooth off");
  EXPECT_EQ(moved(normals(near + " --smooth-max 0"), raw), 0.0);
  const double by_1 = moved(normals(near + " --smooth-max 1"), raw),
               by_3 = moved(normals(near + " --smooth-max 3"), raw);
  EXPECT_GT(by_1, 0.2);
  EXPECT_GT(by_3, 1.5 * by_1);
  // Far away: the bounding radius is sqrt(3) here, so the surface is about 6.4 radii away and the taps are
  // 3 / 6.4^2 = 0.07 pixels apart; with MinDist 7 they are 3 pixels apart again.
  const Image far_raw = normals(far + " --smooth off");
  const double far_by_3 = moved(normals(far + " --smooth-max 3"), far_raw),
               far_min_dist = moved(normals(far + " --smooth-max 3 --smooth-min-dist 7"), far_raw);
  EXPECT_GT(far_min_dist, 0.2);
  EXPECT_LT(far_by_3, far_min_dist / 4);
}

// A scene file (docs/SCENES.md) of four instances of the package, one moving: two frames along its camera
// path, the instance counters in the JSON report, and each frame different because the instance moved.
TEST_F(RenderCli, RendersASceneFileFrameByFrameWithItsInstanceCounters) {
  const fs::path scene = dir_ / "scene.json";
  std::ofstream(scene) << R"({"vxp_scene": 1, "packages": {"box": "box.vxp"},
    "instances": [{"package": "box", "translate": [-1.5, 0, 0]}, {"package": "box", "translate": [1.5, 0, 0]},
                  {"package": "box", "translate": [0, 1.5, 0], "spin": {"axis": [0, 0, 1], "degrees_per_frame": 30}},
                  {"package": "box", "translate": [0, 0, 40]}],
    "lights": [{"direction": [0, 0, 1]}],
    "camera": {"eye": [0, 0, 8], "target": [0, 0, 0]}})";
  const fs::path out = dir_ / "scene.png";
  const CommandResult run =
      vxp_run("--json render " + quoted(scene) + " -o " + quoted(out) + " --size 96x64 --frames 2 --stats");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto report = nlohmann::json::parse(run.out);
  EXPECT_EQ(report["scene"], scene.string());
  ASSERT_EQ(report["frames"].size(), 2u);
  const auto& stats = report["frames"][0]["stats"];
  EXPECT_EQ(stats["instances_drawn"], 3) << stats.dump();
  EXPECT_EQ(stats["instances_culled"], 1) << "the one behind the camera";
  Image first, second;
  std::string error;
  ASSERT_TRUE(read_image(report["frames"][0]["image"].get<std::string>(), first, error)) << error;
  ASSERT_TRUE(read_image(report["frames"][1]["image"].get<std::string>(), second, error)) << error;
  EXPECT_NE(first.pixels, second.pixels) << "the spinning instance moved between the frames";
}

TEST_F(RenderCli, ABadSceneFileIsExitTwoNamingTheFileAndTheLocation) {
  const fs::path scene = dir_ / "bad.json";
  std::ofstream(scene) << R"({"vxp_scene": 1, "packages": {"box": "box.vxp"}, "instances": [{"package": "bx"}]})";
  const CommandResult run = vxp_run("render " + quoted(scene) + " -o " + quoted(dir_ / "never.png"));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find(scene.string()), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("instances[0].package"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir_ / "never.png"));
  // A missing package is named with the scene file and its entry.
  std::ofstream(scene) << R"({"vxp_scene": 1, "packages": {"gone": "gone.vxp"}, "instances": [{"package": "gone"}]})";
  const CommandResult missing = vxp_run("render " + quoted(scene) + " -o " + quoted(dir_ / "never.png"));
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("packages.gone"), std::string::npos) << missing.err;
}
