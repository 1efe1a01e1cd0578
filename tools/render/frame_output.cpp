#include "frame_output.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tools/common/atomic_output.h"
#include "vxp/formats/error.h"

namespace vxp {

namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

void write_image(const std::filesystem::path& path, const OIIO::ImageSpec& spec, const void* pixels) {
  write_atomically(path, [&](const std::filesystem::path& temporary) {
    auto out = OIIO::ImageOutput::create(temporary.string());
    if (!out || !out->open(temporary.string(), spec) || !out->write_image(spec.format, pixels) || !out->close())
      throw Error(ErrorKind::environment,
                  path.string() + ": cannot write the image: " + (out ? out->geterror() : OIIO::geterror()));
  });
}

}  // namespace

void write_colour_image(const FrameImages& frame, const std::filesystem::path& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".png") {
    OIIO::ImageSpec spec(frame.width, frame.height, 4, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    write_image(path, spec, frame.colour.data());
  } else if (ext == ".exr") {
    std::vector<float> linear(frame.colour.size());
    for (std::size_t i = 0; i < linear.size(); ++i) {
      const float c = frame.colour[i] / 255.0f;
      linear[i] = i % 4 == 3 ? c : c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
    }
    OIIO::ImageSpec spec(frame.width, frame.height, 4, OIIO::TypeDesc::FLOAT);
    spec.attribute("oiio:ColorSpace", "Linear");
    write_image(path, spec, linear.data());
  } else {
    throw Error(ErrorKind::usage, "-o " + path.string() + ": expected a .png or .exr file name");
  }
}

void write_aux_exr(const FrameImages& frame, const std::filesystem::path& path) {
  if (lower_extension(path) != ".exr")
    throw Error(ErrorKind::usage, "--aux " + path.string() + ": expected a .exr file name");
  constexpr int kChannels = 8;
  OIIO::ImageSpec spec(frame.width, frame.height, kChannels, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"Z", "N.X", "N.Y", "N.Z", "albedo.R", "albedo.G", "albedo.B", "coverage"};
  spec.z_channel = 0;
  std::vector<float> pixels(frame.pixels() * kChannels);
  for (std::size_t i = 0; i < frame.pixels(); ++i) {
    float* p = &pixels[i * kChannels];
    p[0] = frame.depth[i];
    std::copy_n(&frame.normal[i * 3], 3, p + 1);
    std::copy_n(&frame.albedo[i * 3], 3, p + 4);
    p[7] = frame.coverage[i];
  }
  write_image(path, spec, pixels.data());
}

void check_image_path(const std::string& option, const std::filesystem::path& path, bool exr_only) {
  const std::string ext = lower_extension(path);
  if (ext != ".exr" && (exr_only || ext != ".png"))
    throw Error(ErrorKind::usage,
                option + " " + path.string() + ": expected a " + (exr_only ? ".exr" : ".png or .exr") + " file name");
  const auto folder = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  if (!std::filesystem::is_directory(folder))
    throw Error(ErrorKind::environment,
                option + " " + path.string() + ": the folder " + folder.string() + " does not exist");
}

std::filesystem::path numbered_path(const std::filesystem::path& path, int frame) {
  char suffix[16];
  std::snprintf(suffix, sizeof suffix, "_%04d", frame);
  std::filesystem::path numbered = path;
  std::string name = path.stem().string();
  name += suffix;
  name += path.extension().string();
  numbered.replace_filename(name);
  return numbered;
}

}  // namespace vxp
