// Writing rendered frames: the shaded image as PNG (RGBA, alpha 0 where nothing was drawn) and the G-buffer
// as a multi-channel EXR for verification (depth, normal, albedo, coverage), through OpenImageIO, each
// written to a temporary file and renamed so a failed or killed render never leaves a broken image.
#pragma once

#include <filesystem>

#include "vxp/runtime/renderer.h"

namespace vxp {

// By extension: .png (8-bit sRGB RGBA) or .exr (half RGBA, linear from the sRGB pixels). Throws vxp::Error
// (usage) for another extension, (environment) when the file cannot be written.
void write_colour_image(const FrameImages& frame, const std::filesystem::path& path);
// Channels Z (linear view depth, 0 where nothing), N.X N.Y N.Z (view-space normal, after smoothing),
// albedo.R albedo.G albedo.B (linear), coverage (0 nothing, 1 triangle, 2 voxel); float32.
void write_aux_exr(const FrameImages& frame, const std::filesystem::path& path);

// Checks, before any rendering, that `path` can be written as `option` asks: a .png or .exr colour image
// (`exr_only`: an .exr) in an existing folder. Throws vxp::Error: usage for the extension, environment for
// a folder that does not exist.
void check_image_path(const std::string& option, const std::filesystem::path& path, bool exr_only);

// "out.png" with frame 3 of a turntable -> "out_0003.png".
std::filesystem::path numbered_path(const std::filesystem::path& path, int frame);

}  // namespace vxp
