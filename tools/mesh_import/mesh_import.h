// Mesh import for the voxelize stage: reads OBJ, PLY, STL, OFF (OpenMesh) and glTF 2.0 / GLB (tinygltf,
// KHR_draco_mesh_compression through Draco) into one flat triangle soup with per-corner texture coordinates and
// vertex colours, per-triangle material ids and the materials' base colour (factor and texture, decoded by
// OpenImageIO) and alpha mode.
//
// Colour is what glTF 2.0 (3.9.2) defines: base colour = baseColorFactor * texture * COLOR_0, all linear, RGBA.
// Vertex colours come from glTF COLOR_0 (float, normalized ubyte or ushort; VEC3 or VEC4: linear, as glTF says),
// PLY red/green/blue[/alpha] (uchar or ushort: sRGB-encoded like an 8- or 16-bit image, decoded here; float or
// double: linear, like a float image) and OBJ `v x y z r g b` (0..1: linear, like Kd; a file whose colours exceed
// 1 is taken as 0..255 sRGB). What the soup cannot carry (normal and occlusion maps, unknown glTF extensions,
// skins, morph targets, points and lines) is reported, one line per kind, in `warnings`.
//
// Safe on untrusted input in the sense that every malformed element (an index out of range, an accessor
// past the end of its buffer, a file that does not parse) throws vxp::Error(bad_input) naming the file and
// the element. Fuzzed by tests/fuzz (scripts/fuzz): fuzz_mesh_openmesh and fuzz_mesh_gltf.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vxp/formats/materials.h"

namespace vxp {

// How texture coordinates outside [0, 1] are folded back (glTF sampler wrap modes).
enum class TextureWrap { repeat, clamp_to_edge, mirrored_repeat };

// A base-colour texture, decoded to linear RGB floats (sRGB images are converted on load: filtering and
// averaging happen in linear space). Row 0 is the top of the image, the glTF convention: uv (0, 0) is the
// top-left corner of texel (0, 0).
struct Texture {
  std::string source;  // file name or "<glTF image N>", for messages
  int width = 0;
  int height = 0;
  std::vector<float> rgb;    // width * height * 3, linear
  std::vector<float> alpha;  // width * height (the image's alpha channel, not decoded), or empty: opaque

  // Bilinear sample at uv (glTF convention, v down), wrapping each axis as given.
  std::array<float, 3> sample_bilinear(float u, float v, TextureWrap wrap_s, TextureWrap wrap_t) const;
  // The same of the alpha channel (1 where the image has none).
  float sample_alpha(float u, float v, TextureWrap wrap_s, TextureWrap wrap_t) const;
};

// glTF alphaMode. The voxels are opaque: MASK keeps only the parts of a triangle whose alpha reaches the cutoff;
// BLEND is imported as MASK at 0.5 (with a warning).
enum class AlphaMode { opaque, mask };

struct Material {
  std::string name;
  std::array<float, 3> base_color_factor{1, 1, 1};  // linear RGB (glTF baseColorFactor, OBJ Kd)
  int texture = -1;                                 // index into TriangleSoup::textures, or -1
  TextureWrap wrap_s = TextureWrap::repeat;
  TextureWrap wrap_t = TextureWrap::repeat;
  float base_alpha = 1.0f;  // baseColorFactor[3]
  AlphaMode alpha_mode = AlphaMode::opaque;
  float alpha_cutoff = 0.5f;  // glTF alphaCutoff (MASK): a point is opaque where alpha >= alpha_cutoff
  // glTF's metallic-roughness parameters (3.9.2; glTF defaults where the file leaves them out). Formats without
  // them (OBJ, PLY, STL, OFF) leave `metallic_roughness` false: their packages carry no materials section and
  // are shaded with the renderer's plain model.
  bool metallic_roughness = false;
  float metallic = 1.0f;                   // metallicFactor, [0, 1]
  float roughness = 1.0f;                  // roughnessFactor, [0, 1]
  std::array<float, 3> emissive{0, 0, 0};  // emissiveFactor, linear
};

// What the importer dropped or replaced, so the caller can say so (each is also a line in `warnings`).
struct ImportStats {
  std::uint64_t non_triangle_primitives = 0;  // glTF points / lines primitives, skipped
  std::uint64_t missing_textures = 0;         // textures that could not be read: the factor alone is used
  std::uint64_t degenerate_faces = 0;         // faces with a repeated vertex (OpenMesh drops them)
};

// Triangles as three corners each, in object (source file) coordinates with node transforms applied.
// Vertices are not shared: the voxelizer needs nothing else and it keeps glTF instancing simple.
struct TriangleSoup {
  std::vector<std::array<double, 3>> corners;  // 3 per triangle
  std::vector<std::array<float, 2>> uvs;       // 3 per triangle (glTF convention, v down), or empty
  std::vector<std::array<float, 4>> colors;    // 3 per triangle, linear RGBA vertex colour, or empty (white)
  std::vector<std::array<float, 3>> normals;   // 3 per triangle, the file's unit normals, or empty (none given)
  std::vector<std::int32_t> material;          // per triangle, index into materials
  std::vector<Material> materials;             // at least one
  std::vector<Texture> textures;
  ImportStats stats;
  std::vector<std::string> warnings;

  std::size_t triangle_count() const { return corners.size() / 3; }
  bool has_uvs() const { return !uvs.empty(); }
  bool has_colors() const { return !colors.empty(); }
  bool has_normals() const { return !normals.empty(); }
};

// The package's material table of `soup` (vxp/formats/materials.h): one entry per soup material, in order, when
// its materials are glTF metallic-roughness ones; empty otherwise (the package then has no materials section, and
// the renderer shades with its plain model).
std::vector<MaterialParameters> package_materials(const TriangleSoup& soup);

struct ImportOptions {
  // A base-colour texture applied to every material that has none (for meshes such as an OBJ without
  // mtllib). Empty: none. A texture named here that cannot be read is an error, not a warning.
  std::filesystem::path texture;
};

// Reads a mesh by extension (.obj .ply .stl .off .gltf .glb, case-insensitive). Polygons are split into
// triangle fans; glTF triangle strips and fans are converted; the default scene (or scene 0, or, with no
// scenes, every root node) is flattened with its node transforms. OBJ/PLY/OFF v coordinates are flipped
// (v' = 1 - v) into the glTF convention.
// Throws vxp::Error(bad_input) for a file that does not parse, an index out of range, an accessor out of
// bounds, or a mesh without triangles; vxp::Error(environment) for a file that cannot be opened.
// Faces with a non-finite coordinate are kept here: the voxelizer skips and counts them.
TriangleSoup import_mesh(const std::filesystem::path& path, const ImportOptions& options = {});

// Reads an image with OpenImageIO into a linear RGB texture (8- and 16-bit images and images tagged sRGB are
// decoded from sRGB; float images are taken as linear). Throws vxp::Error(bad_input) if it cannot be read.
Texture read_texture(const std::filesystem::path& path);
// The same from encoded bytes in memory (an embedded glTF image); `format_hint` is a file name whose
// extension names the format (e.g. "image.png").
Texture decode_texture(const void* data, std::size_t size, const std::string& format_hint, const std::string& source);

}  // namespace vxp
