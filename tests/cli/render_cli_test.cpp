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

TEST_F(RenderCli, JsonStatsReportTheImagePassTimesSlotsAndLevel) {
  const fs::path out = dir_ / "out.png";
  const CommandResult run = render("--json --stats -o " + quoted(out) + " --size 96x64");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  nlohmann::json report;
  ASSERT_NO_THROW(report = nlohmann::json::parse(run.out)) << run.out;
  ASSERT_TRUE(report.contains("frames") && report["frames"].is_array() && report["frames"].size() == 1) << run.out;
  const auto& frame = report["frames"][0];
  ASSERT_TRUE(frame.contains("image")) << run.out;
  EXPECT_EQ(frame["image"], out.string());
  EXPECT_TRUE(fs::exists(out));
  ASSERT_TRUE(frame.contains("stats")) << run.out;
  const auto& stats = frame["stats"];
  ASSERT_TRUE(stats.contains("gpu_ms") && stats["gpu_ms"].contains("filter")) << run.out;
  EXPECT_TRUE(stats["gpu_ms"]["filter"].is_number());
  EXPECT_GE(stats["gpu_ms"]["filter"].get<double>(), 0.0);
  ASSERT_TRUE(stats.contains("slots_filled") && stats["slots_filled"].is_number()) << run.out;
  EXPECT_GT(stats["slots_filled"].get<double>(), 0.0);
  ASSERT_TRUE(stats.contains("level") && stats["level"].is_number_integer()) << run.out;
  EXPECT_GE(stats["level"].get<int>(), 0);
  EXPECT_LE(stats["level"].get<int>(), 6);
}

// --pass-timing finish: each pass between two glFinish calls, so the passes' times add up to at most the frame's.
TEST_F(RenderCli, FinishTimedPassesAddUpToAtMostTheFrameTime) {
  const fs::path out = dir_ / "out.png";
  const CommandResult run = render("--json --stats --pass-timing finish -o " + quoted(out) + " --size 96x64");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  nlohmann::json report;
  ASSERT_NO_THROW(report = nlohmann::json::parse(run.out)) << run.out;
  const auto& stats = report["frames"][0]["stats"];
  double sum = 0;
  for (const char* pass : {"clear", "proxy", "filter", "billboards", "smooth", "shade"}) {
    ASSERT_TRUE(stats["gpu_ms"].contains(pass)) << pass << ": " << run.out;
    EXPECT_GT(stats["gpu_ms"][pass].get<double>(), 0.0) << pass;
    sum += stats["gpu_ms"][pass].get<double>();
  }
  EXPECT_NEAR(stats["gpu_total_ms"].get<double>(), sum, 1e-6 * sum);
  EXPECT_LE(sum, stats["cpu_ms"].get<double>());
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

TEST_F(RenderCli, CompareAgainstTheReferenceReportsAHighSilhouetteIou) {
  const fs::path out = dir_ / "out.png";
  const CommandResult run =
      render("--json --reference " + quoted(mesh_) + " --compare -o " + quoted(out) + " --size 96x64");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  nlohmann::json report;
  ASSERT_NO_THROW(report = nlohmann::json::parse(run.out)) << run.out;
  ASSERT_TRUE(report.contains("frames") && !report["frames"].empty()) << run.out;
  const auto& frame = report["frames"][0];
  ASSERT_TRUE(frame.contains("comparison") && frame["comparison"].contains("silhouette_iou")) << run.out;
  const double iou = frame["comparison"]["silhouette_iou"].get<double>();
  EXPECT_GT(iou, 0.8);
  EXPECT_LE(iou, 1.0);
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
  ASSERT_GT(bytes.size(), 64u);
  for (std::size_t i = bytes.size() / 2; i < bytes.size() / 2 + 16; ++i) bytes[i] ^= std::byte{0xff};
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
