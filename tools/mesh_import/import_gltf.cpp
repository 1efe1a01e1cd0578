// glTF 2.0 and GLB through tinygltf: the default scene flattened with its node transforms, triangle
// primitives (strips and fans converted), NORMAL, COLOR_0, baseColorFactor / baseColorTexture, alphaMode /
// alphaCutoff, and KHR_draco_mesh_compression primitives decoded with Draco (Debian's tinygltf is built without
// TINYGLTF_ENABLE_DRACO, so the compressed buffer view is handed to draco::Decoder here). Images are decoded by
// OpenImageIO, not tinygltf's stb_image.
#include <draco/compression/decode.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <optional>
#include <set>

#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>

#include "tools/mesh_import/file_problem.h"
#include "tools/mesh_import/import_internal.h"
#include "vxp/formats/error.h"

namespace vxp::detail {
namespace {

// tinygltf's image callback: keep the encoded bytes; OpenImageIO decodes them when a material needs them.
// Debian's tinygltf 2.7 hands over an image stored in a bufferView as &buffer.data[byteOffset] and the view's
// byteLength, unchecked against the buffer (found by fuzz_mesh_gltf, issue 25: a 4.6 KiB GLB whose image view ran
// 2,433 bytes past its buffer was read out of bounds), so the view is checked here against `model_data`, the model
// being loaded, whose buffers and views tinygltf has read by then.
bool keep_encoded_image(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                        const unsigned char* bytes, int size, void* model_data) {
  const auto& model = *static_cast<const tinygltf::Model*>(model_data);
  if (image->bufferView >= 0) {
    const tinygltf::BufferView& view = model.bufferViews.at(static_cast<std::size_t>(image->bufferView));
    const std::size_t buffer_bytes = model.buffers.at(static_cast<std::size_t>(view.buffer)).data.size();
    if (view.byteOffset > buffer_bytes || view.byteLength > buffer_bytes - view.byteOffset ||
        view.byteLength != static_cast<std::size_t>(size)) {
      if (err)
        *err += "image[" + std::to_string(index) + "]: bufferView " + std::to_string(image->bufferView) + " (bytes " +
                std::to_string(view.byteOffset) + "+" + std::to_string(view.byteLength) +
                ") reaches past the end of its buffer of " + std::to_string(buffer_bytes) + " bytes";
      return false;
    }
  }
  image->image.assign(bytes, bytes + size);
  image->width = image->height = 0;
  return true;
}

// Draco 1.5 (Debian's) allocates its corner table for the face count an edgebreaker stream's header claims, before it
// reads anything the faces are made of: a 279-byte stream claiming 197,668,439 faces asked for 2.4 GB (found by
// fuzz_mesh_draco, issue 25; a 92-byte version 1.1 stream of 16.8 million faces took 11 s). Real streams hold under a
// face per byte (the assimp Draco test models: 0.14 to 0.78), so counts over 256 per byte of the stream are refused
// before Draco reads it. The counts are read as Draco 1.5's decoder reads them (MeshEdgebreakerDecoder::
// InitializeDecoder, MeshEdgebreakerDecoderImpl::DecodeConnectivity): after the 11-byte header ("DRACO", version,
// geometry type, method, flags) the traversal decoder's type, then before version 2.2 the count of new vertices, then
// the vertex and face counts; 32-bit before version 2.0, varints from it. Streams with metadata (read before the
// connectivity) and other methods go to Draco as they are (its sequential decoder checks its face count itself).
std::optional<std::string> draco_count_problem(const unsigned char* data, std::size_t size) {
  if (size < 12 || std::memcmp(data, "DRACO", 5) != 0) return std::nullopt;
  const int version = data[5] << 8 | data[6], geometry = data[7], method = data[8];
  const int flags = data[9] | data[10] << 8;
  constexpr int kTriangularMesh = 1, kEdgebreaker = 1, kMetadataFlag = 0x8000;
  if (version < 0x100 || version > 0x202 || geometry != kTriangularMesh || method != kEdgebreaker ||
      (version >= 0x103 && (flags & kMetadataFlag)))
    return std::nullopt;
  std::size_t at = 12;  // after the traversal decoder's type
  auto count = [&](std::uint64_t& value) {
    value = 0;
    if (version < 0x200) {
      if (size - at < 4) return false;
      value = std::uint64_t(data[at]) | std::uint64_t(data[at + 1]) << 8 | std::uint64_t(data[at + 2]) << 16 |
              std::uint64_t(data[at + 3]) << 24;
      at += 4;
      return true;
    }
    for (int shift = 0; at < size && shift < 64; shift += 7) {
      const unsigned char c = data[at++];
      value |= std::uint64_t(c & 0x7f) << shift;
      if (!(c & 0x80)) return true;
    }
    return false;
  };
  std::uint64_t new_vertices = 0, vertices = 0, faces = 0;
  if ((version < 0x202 && !count(new_vertices)) || !count(vertices) || !count(faces)) return std::nullopt;
  const std::uint64_t most = 1024 + 256 * std::uint64_t(size);
  if (faces > most || vertices > most || new_vertices > most)
    return "the stream's header claims " + std::to_string(vertices) + " vertices and " + std::to_string(faces) +
           " faces in " + std::to_string(size) + " bytes (at most " + std::to_string(most) + " each are believed)";
  return std::nullopt;
}

// Debian's tinygltf rejects a primitive whose indices accessor has no bufferView ("accessor[N] invalid
// bufferView"), which is how every KHR_draco_mesh_compression primitive is written: its indices live in the
// Draco stream. Drop those primitives' "indices" from the JSON before tinygltf parses it. Returns false (and
// leaves `json_text` alone) when there is nothing to change or it is not JSON (tinygltf then reports that).
bool drop_draco_indices(std::string& json_text) {
  if (json_text.find("KHR_draco_mesh_compression") == std::string::npos) return false;
  nlohmann::json doc = nlohmann::json::parse(json_text, nullptr, false);
  if (doc.is_discarded() || !doc.contains("meshes") || !doc["meshes"].is_array()) return false;
  bool changed = false;
  for (auto& mesh : doc["meshes"]) {
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
    for (auto& primitive : mesh["primitives"]) {
      if (primitive.is_object() && primitive.contains("extensions") && primitive["extensions"].is_object() &&
          primitive["extensions"].contains("KHR_draco_mesh_compression") && primitive.contains("indices")) {
        primitive.erase("indices");
        changed = true;
      }
    }
  }
  if (changed) json_text = doc.dump();
  return changed;
}

// The same inside a GLB container (12-byte header, then length-prefixed chunks, the first one JSON).
bool drop_draco_indices_glb(std::string& glb) {
  auto u32 = [&](std::size_t at) {
    std::uint32_t v;
    std::memcpy(&v, glb.data() + at, 4);
    return v;
  };
  if (glb.size() < 20 || std::memcmp(glb.data(), "glTF", 4) != 0) return false;
  const std::uint32_t json_length = u32(12);
  if (u32(16) != 0x4E4F534Au || 20 + static_cast<std::size_t>(json_length) > glb.size()) return false;
  std::string json_text(glb.data() + 20, json_length);
  if (!drop_draco_indices(json_text)) return false;
  while (json_text.size() % 4) json_text.push_back(' ');
  std::string out(glb.begin(), glb.begin() + 12);
  auto put = [&](std::uint32_t v) {
    const auto* b = reinterpret_cast<const char*>(&v);
    out.insert(out.end(), b, b + 4);
  };
  put(static_cast<std::uint32_t>(json_text.size()));
  put(0x4E4F534Au);
  out.insert(out.end(), json_text.begin(), json_text.end());
  out.insert(out.end(), glb.begin() + 20 + json_length, glb.end());
  const std::uint32_t total = static_cast<std::uint32_t>(out.size());
  std::memcpy(out.data() + 8, &total, 4);
  glb = std::move(out);
  return true;
}

struct GltfReader {
  const std::filesystem::path& path;
  const tinygltf::Model& model;
  TriangleSoup soup;
  std::map<int, int> material_of;  // glTF material -> soup material
  std::map<int, int> texture_of;   // glTF image -> soup texture (-1: unreadable)
  // What is not carried, counted so that each kind is one warning (see warn_not_carried).
  std::uint64_t points = 0, lines = 0, morphed = 0, skinned_nodes = 0;
  std::uint64_t normal_maps = 0, occlusion_maps = 0, blended = 0, metallic_roughness_maps = 0, emissive_maps = 0;

  std::string where_primitive(int mesh, int primitive) const {
    return "mesh " + std::to_string(mesh) + " primitive " + std::to_string(primitive);
  }

  // The bytes of one accessor element i, after checking that the whole accessor lies in its buffer.
  struct AccessorView {
    const unsigned char* data = nullptr;
    std::size_t stride = 0;
    std::size_t count = 0;
    int component_type = 0;
    int components = 0;
    bool normalized = false;
  };

  AccessorView view_of(int index, const std::string& where) const {
    if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size())
      throw_bad_input(path, where, "accessor " + std::to_string(index) + " does not exist");
    const auto& accessor = model.accessors[index];
    const std::string here = where + ": accessor " + std::to_string(index);
    if (accessor.sparse.isSparse) throw_bad_input(path, here, "sparse accessors are not supported");
    if (accessor.bufferView < 0 || static_cast<std::size_t>(accessor.bufferView) >= model.bufferViews.size())
      throw_bad_input(path, here, "has no valid bufferView");
    const auto& view = model.bufferViews[accessor.bufferView];
    if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model.buffers.size())
      throw_bad_input(path, here, "buffer view refers to a missing buffer");
    const auto& buffer = model.buffers[view.buffer];
    const int component_size = tinygltf::GetComponentSizeInBytes(accessor.componentType);
    const int components = tinygltf::GetNumComponentsInType(accessor.type);
    if (component_size <= 0 || components <= 0) throw_bad_input(path, here, "unknown component or element type");
    const std::size_t element = static_cast<std::size_t>(component_size) * components;
    const std::size_t stride = view.byteStride ? view.byteStride : element;
    // Found in hardening (issue 8): a count near 2^64 / stride wrapped `need` around, passed the check, and the
    // vector for the positions threw length_error. Compare without products or sums that can overflow.
    if (view.byteOffset > buffer.data.size() || view.byteLength > buffer.data.size() - view.byteOffset ||
        accessor.byteOffset > view.byteLength ||
        (accessor.count > 0 && (element > view.byteLength - accessor.byteOffset ||
                                accessor.count - 1 > (view.byteLength - accessor.byteOffset - element) / stride)))
      throw_bad_input(path, here,
                      "reaches past the end of its buffer (" + std::to_string(accessor.count) + " elements of " +
                          std::to_string(stride) + " bytes from offset " + std::to_string(accessor.byteOffset) +
                          " in a view of " + std::to_string(view.byteLength) + " bytes, buffer holds " +
                          std::to_string(buffer.data.size()) + ")");
    const std::size_t need = accessor.count == 0 ? 0 : accessor.byteOffset + stride * (accessor.count - 1) + element;
    if (need > view.byteLength)
      throw_bad_input(path, here,
                      "reaches past the end of its buffer (" + std::to_string(need) + " bytes needed in a view of " +
                          std::to_string(view.byteLength) + ", buffer holds " + std::to_string(buffer.data.size()) +
                          ")");
    return {buffer.data.data() + view.byteOffset + accessor.byteOffset,
            stride,
            accessor.count,
            accessor.componentType,
            components,
            accessor.normalized};
  }

  static double component(const AccessorView& v, std::size_t i, int c) {
    const unsigned char* p = v.data + v.stride * i;
    switch (v.component_type) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float f;
        std::memcpy(&f, p + 4 * c, 4);
        return f;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return v.normalized ? p[c] / 255.0 : p[c];
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        std::uint16_t s;
        std::memcpy(&s, p + 2 * c, 2);
        return v.normalized ? s / 65535.0 : s;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        std::uint32_t u;
        std::memcpy(&u, p + 4 * c, 4);
        return u;
      }
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const auto b = static_cast<std::int8_t>(p[c]);
        return v.normalized ? std::max(b / 127.0, -1.0) : b;
      }
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        std::int16_t s;
        std::memcpy(&s, p + 2 * c, 2);
        return v.normalized ? std::max(s / 32767.0, -1.0) : s;
      }
      default:
        return 0;
    }
  }

  int texture_for_image(int image_index, const std::string& where) {
    auto found = texture_of.find(image_index);
    if (found != texture_of.end()) return found->second;
    int result = -1;
    const std::string name = "glTF image " + std::to_string(image_index);
    if (image_index < 0 || static_cast<std::size_t>(image_index) >= model.images.size()) {
      soup.warnings.push_back(path.string() + ": " + where + ": " + name + " does not exist; using the factor alone");
      ++soup.stats.missing_textures;
    } else {
      const auto& image = model.images[image_index];
      std::string hint = "image.png";
      if (image.mimeType == "image/jpeg")
        hint = "image.jpg";
      else if (!image.uri.empty() && image.uri.rfind("data:", 0) != 0)
        hint = image.uri;
      try {
        if (image.image.empty()) throw_bad_input(path, name, "could not be loaded (" + image.uri + ")");
        soup.textures.push_back(decode_texture(
            image.image.data(), image.image.size(), hint,
            path.string() + " (" + name + (image.uri.rfind("data:", 0) == 0 ? "" : " " + image.uri) + ")"));
        result = static_cast<int>(soup.textures.size()) - 1;
      } catch (const Error& e) {
        ++soup.stats.missing_textures;
        soup.warnings.push_back(std::string(e.what()) + "; using the material factor alone");
      }
    }
    texture_of[image_index] = result;
    return result;
  }

  static TextureWrap wrap_of(int mode) {
    if (mode == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) return TextureWrap::clamp_to_edge;
    if (mode == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT) return TextureWrap::mirrored_repeat;
    return TextureWrap::repeat;
  }

  // A glTF factor that must lie in [0, 1] (metallicFactor, roughnessFactor).
  float unit_factor(double value, const std::string& where, const char* key) const {
    if (!(value >= 0.0 && value <= 1.0))
      throw Error(ErrorKind::bad_input,
                  path.string() + ": " + where + ": " + key + " " + std::to_string(value) + " is not in [0, 1]");
    return static_cast<float>(value);
  }

  int material_for(int index) {
    auto found = material_of.find(index);
    if (found != material_of.end()) return found->second;
    Material material;
    if (index >= 0 && static_cast<std::size_t>(index) < model.materials.size()) {
      const auto& source = model.materials[index];
      const std::string where = "material " + std::to_string(index);
      material.name = source.name.empty() ? where : source.name;
      const auto& pbr = source.pbrMetallicRoughness;
      for (int c = 0; c < 3 && static_cast<std::size_t>(c) < pbr.baseColorFactor.size(); ++c)
        material.base_color_factor[c] = static_cast<float>(pbr.baseColorFactor[c]);
      if (pbr.baseColorFactor.size() == 4) material.base_alpha = static_cast<float>(pbr.baseColorFactor[3]);
      if (source.alphaMode == "MASK") {
        material.alpha_mode = AlphaMode::mask;
        material.alpha_cutoff = static_cast<float>(source.alphaCutoff);
      } else if (source.alphaMode == "BLEND") {
        material.alpha_mode = AlphaMode::mask;  // voxels are opaque: the more opaque half is kept
        material.alpha_cutoff = 0.5f;
        ++blended;
      }
      if (source.normalTexture.index >= 0) ++normal_maps;
      if (source.occlusionTexture.index >= 0) ++occlusion_maps;
      if (pbr.metallicRoughnessTexture.index >= 0) ++metallic_roughness_maps;
      if (source.emissiveTexture.index >= 0) ++emissive_maps;
      material.metallic = unit_factor(pbr.metallicFactor, where, "metallicFactor");
      material.roughness = unit_factor(pbr.roughnessFactor, where, "roughnessFactor");
      for (int c = 0; c < 3 && static_cast<std::size_t>(c) < source.emissiveFactor.size(); ++c) {
        const double e = source.emissiveFactor[c];
        if (!(e >= 0.0) || !std::isfinite(e))
          throw Error(ErrorKind::bad_input, path.string() + ": " + where + ": emissiveFactor " + std::to_string(e) +
                                                " is not a finite number >= 0");
        material.emissive[c] = static_cast<float>(e);
      }
      const int tex = pbr.baseColorTexture.index;
      if (tex >= 0) {
        if (static_cast<std::size_t>(tex) >= model.textures.size()) {
          soup.warnings.push_back(path.string() + ": " + where + ": texture " + std::to_string(tex) +
                                  " does not exist; using the factor alone");
          ++soup.stats.missing_textures;
        } else if (pbr.baseColorTexture.texCoord != 0) {
          soup.warnings.push_back(path.string() + ": " + where + ": base colour uses TEXCOORD_" +
                                  std::to_string(pbr.baseColorTexture.texCoord) +
                                  ", only set 0 is read; texture ignored");
        } else {
          const auto& texture = model.textures[tex];
          material.texture = texture_for_image(texture.source, where);
          if (texture.sampler >= 0 && static_cast<std::size_t>(texture.sampler) < model.samplers.size()) {
            material.wrap_s = wrap_of(model.samplers[texture.sampler].wrapS);
            material.wrap_t = wrap_of(model.samplers[texture.sampler].wrapT);
          }
        }
      }
    } else {
      material.name = "default";
    }
    material.metallic_roughness = true;  // glTF's default material is metallic-roughness too (metallic 1, rough 1)
    soup.materials.push_back(material);
    return material_of[index] = static_cast<int>(soup.materials.size()) - 1;
  }

  // Corner lists of one primitive in triangle order (strips and fans unrolled).
  std::vector<std::uint32_t> triangle_corners(int mode, std::vector<std::uint32_t> indices) const {
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      indices.resize(indices.size() - indices.size() % 3);
      return indices;
    }
    std::vector<std::uint32_t> out;
    for (std::size_t i = 2; i < indices.size(); ++i) {
      if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        // Keep the winding of every second triangle consistent.
        if (i % 2 == 0)
          out.insert(out.end(), {indices[i - 2], indices[i - 1], indices[i]});
        else
          out.insert(out.end(), {indices[i - 1], indices[i - 2], indices[i]});
      } else {  // fan
        out.insert(out.end(), {indices[0], indices[i - 1], indices[i]});
      }
    }
    return out;
  }

  // Gives corners [from, end) of the soup (whole triangles) their face's unit normal.
  void fill_face_normals(std::size_t from) {
    for (std::size_t t = from / 3; t < soup.triangle_count(); ++t) {
      const auto* c = &soup.corners[3 * t];
      const glm::dvec3 a(c[0][0], c[0][1], c[0][2]), b(c[1][0], c[1][1], c[1][2]), d(c[2][0], c[2][1], c[2][2]);
      const glm::dvec3 n = glm::cross(b - a, d - a);
      const double length = glm::length(n);
      const glm::dvec3 unit = length > 0 && std::isfinite(length) ? n / length : glm::dvec3(0, 0, 1);
      for (int k = 0; k < 3; ++k) soup.normals.push_back({float(unit.x), float(unit.y), float(unit.z)});
    }
  }

  // Per-vertex attributes of one primitive besides its positions; each empty where the primitive has none.
  struct VertexAttributes {
    std::vector<std::array<float, 2>> uvs;
    std::vector<std::array<float, 4>> colors;  // linear RGBA
    std::vector<glm::dvec3> normals;
  };

  void add_triangles(const glm::dmat4& transform, const std::vector<glm::dvec3>& positions,
                     const VertexAttributes& attributes, const std::vector<std::uint32_t>& corners, int material,
                     const std::string& where) {
    for (std::size_t c = 0; c < corners.size(); ++c)
      if (corners[c] >= positions.size())
        throw_bad_input(path, where,
                        "index " + std::to_string(corners[c]) + " out of range (POSITION has " +
                            std::to_string(positions.size()) + " vertices)");
    const auto& uvs = attributes.uvs;
    const auto& colors = attributes.colors;
    const auto& normals = attributes.normals;
    // A mix of primitives with and without uvs: corners of those without get (0, 0); without colours, white;
    // without normals, the face normal (what the reference's welding would not change on a flat face).
    const bool keep_uvs = !uvs.empty() || !soup.uvs.empty();
    if (keep_uvs) soup.uvs.resize(soup.corners.size(), {0, 0});
    const bool keep_colors = !colors.empty() || !soup.colors.empty();
    if (keep_colors) soup.colors.resize(soup.corners.size(), {1, 1, 1, 1});
    const bool keep_normals = !normals.empty() || !soup.normals.empty();
    if (keep_normals && soup.normals.size() < soup.corners.size()) fill_face_normals(soup.normals.size());
    // Normals go through the inverse transpose of the node's linear part (non-uniform scale keeps them normal).
    const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(glm::dmat3(transform)));
    for (const std::uint32_t c : corners) {
      const glm::dvec3 p = glm::dvec3(transform * glm::dvec4(positions[c], 1.0));
      soup.corners.push_back({p.x, p.y, p.z});
      if (keep_uvs) soup.uvs.push_back(uvs.empty() ? std::array<float, 2>{0, 0} : uvs[c]);
      if (keep_colors) soup.colors.push_back(colors.empty() ? std::array<float, 4>{1, 1, 1, 1} : colors[c]);
      if (!normals.empty()) {
        const glm::dvec3 n = normal_matrix * normals[c];
        const double length = glm::length(n);
        const glm::dvec3 unit = length > 0 && std::isfinite(length) ? n / length : glm::dvec3(0, 0, 1);
        soup.normals.push_back({float(unit.x), float(unit.y), float(unit.z)});
      }
    }
    if (keep_normals && normals.empty()) fill_face_normals(soup.normals.size());
    for (std::size_t t = 0; t < corners.size() / 3; ++t) soup.material.push_back(material);
  }

  void check_count(const AccessorView& attribute, const AccessorView& position, const std::string& where,
                   const char* name) const {
    if (attribute.count != position.count)
      throw_bad_input(path, where,
                      std::string(name) + " has " + std::to_string(attribute.count) + " elements, POSITION " +
                          std::to_string(position.count));
  }

  void read_draco_primitive(const tinygltf::Primitive& primitive, const tinygltf::Value& extension,
                            const glm::dmat4& transform, int material, const std::string& where) {
    const std::string here = where + ": KHR_draco_mesh_compression";
    const int view_index = extension.Get("bufferView").IsInt() ? extension.Get("bufferView").Get<int>() : -1;
    if (view_index < 0 || static_cast<std::size_t>(view_index) >= model.bufferViews.size())
      throw_bad_input(path, here, "bufferView missing or out of range");
    const auto& view = model.bufferViews[view_index];
    if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model.buffers.size() ||
        view.byteOffset + view.byteLength > model.buffers[view.buffer].data.size())
      throw_bad_input(path, here, "buffer view " + std::to_string(view_index) + " reaches past its buffer");
    const unsigned char* stream = model.buffers[view.buffer].data.data() + view.byteOffset;
    if (auto problem = draco_count_problem(stream, view.byteLength)) throw_bad_input(path, here, *problem);
    draco::DecoderBuffer buffer;
    buffer.Init(reinterpret_cast<const char*>(stream), view.byteLength);
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
    if (!decoded.ok()) throw_bad_input(path, here, "Draco cannot decode it: " + decoded.status().error_msg_string());
    const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
    const tinygltf::Value& attributes = extension.Get("attributes");
    auto attribute = [&](const char* name) -> const draco::PointAttribute* {
      const tinygltf::Value& id = attributes.Get(name);
      if (!id.IsInt()) return nullptr;
      return mesh->GetAttributeByUniqueId(static_cast<std::uint32_t>(id.Get<int>()));
    };
    const draco::PointAttribute* position = attribute("POSITION");
    if (!position || position->num_components() < 3) throw_bad_input(path, here, "no POSITION attribute");
    const bool wants_uv = primitive.attributes.count("TEXCOORD_0") > 0;
    const draco::PointAttribute* texcoord = wants_uv ? attribute("TEXCOORD_0") : nullptr;
    const draco::PointAttribute* color = primitive.attributes.count("COLOR_0") > 0 ? attribute("COLOR_0") : nullptr;
    const draco::PointAttribute* normal = primitive.attributes.count("NORMAL") > 0 ? attribute("NORMAL") : nullptr;
    if (normal && normal->num_components() < 3) normal = nullptr;
    if (color && color->num_components() < 3) color = nullptr;
    std::vector<glm::dvec3> positions(mesh->num_points());
    VertexAttributes vertex;
    vertex.uvs.resize(texcoord ? mesh->num_points() : 0);
    vertex.colors.resize(color ? mesh->num_points() : 0);
    vertex.normals.resize(normal ? mesh->num_points() : 0);
    for (draco::PointIndex p(0); p < mesh->num_points(); ++p) {
      float v[3];
      position->ConvertValue<float>(position->mapped_index(p), 3, v);
      positions[p.value()] = {v[0], v[1], v[2]};
      if (texcoord) {
        float t[2];
        texcoord->ConvertValue<float>(texcoord->mapped_index(p), 2, t);
        vertex.uvs[p.value()] = {t[0], t[1]};
      }
      if (color) {  // ConvertValue maps a normalized integer attribute to [0, 1]
        float c[4] = {1, 1, 1, 1};
        color->ConvertValue<float>(color->mapped_index(p),
                                   static_cast<std::int8_t>(std::min<int>(4, color->num_components())), c);
        vertex.colors[p.value()] = {c[0], c[1], c[2], c[3]};
      }
      if (normal) {
        float n[3];
        normal->ConvertValue<float>(normal->mapped_index(p), 3, n);
        vertex.normals[p.value()] = {n[0], n[1], n[2]};
      }
    }
    std::vector<std::uint32_t> corners;
    corners.reserve(mesh->num_faces() * 3);
    for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f)
      for (int c = 0; c < 3; ++c) corners.push_back(mesh->face(f)[c].value());
    add_triangles(transform, positions, vertex, corners, material, where);
  }

  void read_primitive(int mesh_index, int primitive_index, const glm::dmat4& transform) {
    const auto& primitive = model.meshes[mesh_index].primitives[primitive_index];
    const std::string where = where_primitive(mesh_index, primitive_index);
    if (primitive.mode != TINYGLTF_MODE_TRIANGLES && primitive.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        primitive.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      ++soup.stats.non_triangle_primitives;
      ++(primitive.mode == TINYGLTF_MODE_POINTS ? points : lines);
      return;
    }
    if (!primitive.targets.empty()) ++morphed;
    const int material = material_for(primitive.material);
    auto draco = primitive.extensions.find("KHR_draco_mesh_compression");
    if (draco != primitive.extensions.end()) {
      read_draco_primitive(primitive, draco->second, transform, material, where);
      return;
    }
    auto position_attribute = primitive.attributes.find("POSITION");
    if (position_attribute == primitive.attributes.end()) throw_bad_input(path, where, "no POSITION attribute");
    const AccessorView pv = view_of(position_attribute->second, where + " POSITION");
    if (pv.components != 3 || pv.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT)
      throw_bad_input(path, where, "POSITION is not a float VEC3");
    std::vector<glm::dvec3> positions(pv.count);
    for (std::size_t i = 0; i < pv.count; ++i)
      positions[i] = {component(pv, i, 0), component(pv, i, 1), component(pv, i, 2)};
    VertexAttributes attributes;
    auto uv_attribute = primitive.attributes.find("TEXCOORD_0");
    if (uv_attribute != primitive.attributes.end()) {
      const AccessorView tv = view_of(uv_attribute->second, where + " TEXCOORD_0");
      if (tv.components != 2) throw_bad_input(path, where, "TEXCOORD_0 is not a VEC2");
      check_count(tv, pv, where, "TEXCOORD_0");
      attributes.uvs.resize(tv.count);
      for (std::size_t i = 0; i < tv.count; ++i)
        attributes.uvs[i] = {static_cast<float>(component(tv, i, 0)), static_cast<float>(component(tv, i, 1))};
    }
    auto color_attribute = primitive.attributes.find("COLOR_0");
    if (color_attribute != primitive.attributes.end()) {
      const AccessorView cv = view_of(color_attribute->second, where + " COLOR_0");
      const bool type_ok = cv.component_type == TINYGLTF_COMPONENT_TYPE_FLOAT ||
                           ((cv.component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                             cv.component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) &&
                            cv.normalized);
      if ((cv.components != 3 && cv.components != 4) || !type_ok)
        throw_bad_input(path, where, "COLOR_0 is not a VEC3 or VEC4 of floats or normalized unsigned bytes or shorts");
      check_count(cv, pv, where, "COLOR_0");
      attributes.colors.resize(cv.count);
      for (std::size_t i = 0; i < cv.count; ++i)
        for (int c = 0; c < 4; ++c)
          attributes.colors[i][c] = c < cv.components ? static_cast<float>(component(cv, i, c)) : 1.0f;
    }
    auto normal_attribute = primitive.attributes.find("NORMAL");
    if (normal_attribute != primitive.attributes.end()) {
      const AccessorView nv = view_of(normal_attribute->second, where + " NORMAL");
      if (nv.components != 3 || nv.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT)
        throw_bad_input(path, where, "NORMAL is not a float VEC3");
      check_count(nv, pv, where, "NORMAL");
      attributes.normals.resize(nv.count);
      for (std::size_t i = 0; i < nv.count; ++i)
        attributes.normals[i] = {component(nv, i, 0), component(nv, i, 1), component(nv, i, 2)};
    }
    std::vector<std::uint32_t> indices;
    if (primitive.indices >= 0) {
      const AccessorView iv = view_of(primitive.indices, where + " indices");
      if (iv.components != 1) throw_bad_input(path, where, "indices are not SCALAR");
      // glTF 2.0 3.7.2.1: unsigned byte, short or int, not normalized (a float index cast to uint32 was undefined
      // behaviour: found by fuzz_mesh_gltf, tests/fuzz/regressions/gltf/indices-float-accessor).
      if ((iv.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
           iv.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
           iv.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) ||
          iv.normalized)
        throw_bad_input(path, where,
                        "indices are of component type " + std::to_string(iv.component_type) +
                            (iv.normalized ? " (normalized)" : "") +
                            ", not unsigned bytes, shorts or ints (5121, 5123, 5125)");
      indices.resize(iv.count);
      for (std::size_t i = 0; i < iv.count; ++i) indices[i] = static_cast<std::uint32_t>(component(iv, i, 0));
    } else {
      indices.resize(pv.count);
      for (std::size_t i = 0; i < pv.count; ++i) indices[i] = static_cast<std::uint32_t>(i);
    }
    add_triangles(transform, positions, attributes, triangle_corners(primitive.mode, std::move(indices)), material,
                  where);
  }

  static glm::dmat4 local_transform(const tinygltf::Node& node) {
    if (node.matrix.size() == 16) return glm::make_mat4(node.matrix.data());  // column-major, as glTF stores it
    glm::dmat4 t(1.0), r(1.0), s(1.0);
    if (node.translation.size() == 3)
      t[3] = glm::dvec4(node.translation[0], node.translation[1], node.translation[2], 1);
    if (node.rotation.size() == 4)
      r = glm::mat4_cast(glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]));
    if (node.scale.size() == 3)
      s = glm::scale(glm::dmat4(1.0), glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
    return t * r * s;
  }

  void visit(int node_index, const glm::dmat4& parent, std::vector<int>& stack) {
    if (node_index < 0 || static_cast<std::size_t>(node_index) >= model.nodes.size())
      throw_bad_input(path, "node " + std::to_string(node_index), "does not exist");
    if (std::find(stack.begin(), stack.end(), node_index) != stack.end())
      throw_bad_input(path, "node " + std::to_string(node_index),
                      "is its own ancestor (a cycle in the node hierarchy)");
    const auto& node = model.nodes[node_index];
    const glm::dmat4 transform = parent * local_transform(node);
    if (node.mesh >= 0 && node.skin >= 0) ++skinned_nodes;
    if (node.mesh >= 0) {
      if (static_cast<std::size_t>(node.mesh) >= model.meshes.size())
        throw_bad_input(path, "node " + std::to_string(node_index),
                        "mesh " + std::to_string(node.mesh) + " does not exist");
      for (std::size_t p = 0; p < model.meshes[node.mesh].primitives.size(); ++p)
        read_primitive(node.mesh, static_cast<int>(p), transform);
    }
    stack.push_back(node_index);
    for (const int child : node.children) visit(child, transform, stack);
    stack.pop_back();
  }

  // One warning per kind of content the soup does not carry (issue 24: never silence).
  void warn_not_carried() {
    const std::string file = path.string() + ": ";
    auto count = [](std::uint64_t n, const char* one, const char* many) {
      return std::to_string(n) + " " + (n == 1 ? one : many);
    };
    if (points > 0)
      soup.warnings.push_back(file + count(points, "point primitive", "point primitives") +
                              " skipped (only triangles are voxelized)");
    if (lines > 0)
      soup.warnings.push_back(file + count(lines, "line primitive", "line primitives") +
                              " skipped (only triangles are voxelized)");
    if (normal_maps > 0)
      soup.warnings.push_back(file + count(normal_maps, "material has a normal map", "materials have normal maps") +
                              ", not carried: the voxel normals are the geometry's");
    if (occlusion_maps > 0)
      soup.warnings.push_back(file +
                              count(occlusion_maps, "material has an occlusion map", "materials have occlusion maps") +
                              ", not carried");
    if (metallic_roughness_maps > 0)
      soup.warnings.push_back(file +
                              count(metallic_roughness_maps, "material has a metallic-roughness texture",
                                    "materials have metallic-roughness textures") +
                              ", not carried: its metallicFactor and roughnessFactor alone are used");
    if (emissive_maps > 0)
      soup.warnings.push_back(
          file + count(emissive_maps, "material has an emissive texture", "materials have emissive textures") +
          ", not carried: its emissiveFactor alone is used");
    if (blended > 0)
      soup.warnings.push_back(file + count(blended, "material is", "materials are") +
                              " alphaMode BLEND: voxels are opaque, so it is cut out as MASK at alpha 0.5");
    if (skinned_nodes > 0 || !model.skins.empty())
      soup.warnings.push_back(file + count(model.skins.size(), "skin", "skins") + " (" +
                              count(skinned_nodes, "skinned mesh node", "skinned mesh nodes") +
                              ") not carried: the bind pose is voxelized");
    if (morphed > 0)
      soup.warnings.push_back(file + count(morphed, "primitive has", "primitives have") +
                              " morph targets, not carried: the base shape is voxelized");
    // Extensions this importer reads; any other one the file uses is named.
    static const std::set<std::string> known = {"KHR_draco_mesh_compression"};
    std::vector<std::string> unknown;
    for (const std::string& name : model.extensionsUsed)
      if (!known.count(name)) unknown.push_back(name);
    if (!unknown.empty()) {
      std::string names;
      for (const auto& name : unknown) names += (names.empty() ? "" : ", ") + name;
      soup.warnings.push_back(file + count(unknown.size(), "extension", "extensions") + " not carried: " + names);
    }
  }

  void read_scene() {
    std::vector<int> roots;
    if (!model.scenes.empty()) {
      const int scene = model.defaultScene >= 0 && static_cast<std::size_t>(model.defaultScene) < model.scenes.size()
                            ? model.defaultScene
                            : 0;
      roots = model.scenes[scene].nodes;
    } else {  // no scene: every node that is nobody's child
      std::vector<bool> is_child(model.nodes.size(), false);
      for (const auto& node : model.nodes)
        for (const int c : node.children)
          if (c >= 0 && static_cast<std::size_t>(c) < is_child.size()) is_child[c] = true;
      for (std::size_t n = 0; n < model.nodes.size(); ++n)
        if (!is_child[n]) roots.push_back(static_cast<int>(n));
    }
    std::vector<int> stack;
    for (const int root : roots) visit(root, glm::dmat4(1.0), stack);
    warn_not_carried();
  }
};

}  // namespace

TriangleSoup import_gltf(const std::filesystem::path& path, const ImportOptions&) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  loader.SetImageLoader(keep_encoded_image, &model);
  std::string error, warning;
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (!std::ifstream(path, std::ios::binary)) throw_environment(path, "cannot open the file");
  std::string bytes = file_contents(path);
  const std::string base_dir = path.parent_path().string();
  bool ok = false;
  if (extension == ".glb") {
    drop_draco_indices_glb(bytes);
    ok = loader.LoadBinaryFromMemory(&model, &error, &warning, reinterpret_cast<const unsigned char*>(bytes.data()),
                                     static_cast<unsigned int>(bytes.size()), base_dir);
  } else {
    drop_draco_indices(bytes);
    ok = loader.LoadASCIIFromString(&model, &error, &warning, bytes.data(), static_cast<unsigned int>(bytes.size()),
                                    base_dir);
  }
  if (!ok) {
    while (!error.empty() && (error.back() == '\n' || error.back() == ' ')) error.pop_back();
    throw_bad_input(path, "", "tinygltf cannot load it: " + (error.empty() ? std::string("unknown error") : error));
  }
  GltfReader reader{path, model, {}, {}, {}};
  if (!warning.empty()) {
    while (!warning.empty() && warning.back() == '\n') warning.pop_back();
    reader.soup.warnings.push_back(path.string() + ": tinygltf: " + warning);
  }
  reader.read_scene();
  if (reader.soup.materials.empty()) reader.soup.materials.push_back(Material{"default", {1, 1, 1}, -1});
  return std::move(reader.soup);
}

}  // namespace vxp::detail
