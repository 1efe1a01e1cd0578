// OBJ, PLY, STL and OFF through OpenMesh's readers. An importer wrapper sees every face as the reader
// delivers it, so an index out of range becomes an error naming the face instead of OpenMesh's silent skip.
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/importer/ImporterT.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <cmath>
#include <map>
#include <optional>
#include <sstream>

#include "tools/mesh_import/import_internal.h"
#include "vxp/formats/error.h"

namespace vxp::detail {
namespace {

struct ImportTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  using Color = OpenMesh::Vec3f;
};
using Mesh = OpenMesh::PolyMesh_ArrayKernelT<ImportTraits>;

// Records the first face whose vertex index is out of range, and counts faces OpenMesh drops for a repeated
// vertex; then lets OpenMesh's own importer build the mesh (it duplicates vertices of non-manifold faces).
class CheckingImporter : public OpenMesh::IO::ImporterT<Mesh> {
 public:
  // `one_based`: report indices as the file writes them (OBJ counts from 1).
  CheckingImporter(Mesh& mesh, bool one_based) : ImporterT<Mesh>(mesh), mesh_(mesh), one_based_(one_based) {}

  OpenMesh::FaceHandle add_face(const VHandles& indices) override {
    const std::uint64_t face = faces_seen_++;
    for (const auto& vh : indices) {
      if (!bad_index_ && (vh.idx() < 0 || static_cast<std::size_t>(vh.idx()) >= mesh_.n_vertices())) {
        std::ostringstream what;
        what << "vertex index " << vh.idx() + (one_based_ ? 1 : 0) << " out of range (mesh has " << mesh_.n_vertices()
             << " vertices" << (one_based_ ? "; OpenMesh skips vertex lines it cannot parse, such as 'v nan 0 0'" : "")
             << ")";
        bad_index_ = "face " + std::to_string(face + (one_based_ ? 1 : 0)) + ": " + what.str();
      }
    }
    if (bad_index_) return OpenMesh::FaceHandle();
    for (std::size_t a = 0; a < indices.size(); ++a)
      for (std::size_t b = a + 1; b < indices.size(); ++b)
        if (indices[a] == indices[b]) {
          ++degenerate_;
          return OpenMesh::FaceHandle();
        }
    return ImporterT<Mesh>::add_face(indices);
  }

  const std::optional<std::string>& bad_index() const { return bad_index_; }
  std::uint64_t degenerate() const { return degenerate_; }

 private:
  Mesh& mesh_;
  bool one_based_;
  std::uint64_t faces_seen_ = 0;
  std::uint64_t degenerate_ = 0;
  std::optional<std::string> bad_index_;
};

// Keeps OpenMesh's reader chatter (omerr/omlog) off stderr while a file is read.
struct QuietOpenMesh {
  QuietOpenMesh() {
    ::omerr().disable();
    ::omlog().disable();
    ::omout().disable();
  }
  ~QuietOpenMesh() {
    ::omerr().enable();
    ::omlog().enable();
    ::omout().enable();
  }
};

}  // namespace

TriangleSoup import_openmesh(const std::filesystem::path& path, const ImportOptions& options) {
  (void)options;
  Mesh mesh;
  mesh.request_halfedge_texcoords2D();
  mesh.request_vertex_texcoords2D();
  mesh.request_face_texture_index();
  mesh.request_face_colors();
  OpenMesh::IO::Options read_options =
      OpenMesh::IO::Options::FaceTexCoord | OpenMesh::IO::Options::VertexTexCoord | OpenMesh::IO::Options::FaceColor;
  std::string extension = path.extension().string();
  for (auto& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  CheckingImporter importer(mesh, extension == ".obj");
  bool ok = false;
  {
    QuietOpenMesh quiet;
    ok = OpenMesh::IO::IOManager().read(path.string(), importer, read_options);
  }
  if (importer.bad_index()) throw_bad_input(path, "", *importer.bad_index());
  if (!ok) throw_bad_input(path, "", "OpenMesh cannot parse the file");

  TriangleSoup soup;
  soup.stats.degenerate_faces = importer.degenerate();
  if (importer.degenerate() > 0)
    soup.warnings.push_back(std::to_string(importer.degenerate()) + " faces with a repeated vertex skipped");

  const bool halfedge_uv = read_options.face_has_texcoord();
  const bool vertex_uv = !halfedge_uv && read_options.vertex_has_texcoord();
  const bool face_color = read_options.face_has_color();

  // OBJ map_Kd names, by OpenMesh's texture index.
  std::map<int, std::string> texture_names;
  OpenMesh::MPropHandleT<std::map<int, std::string>> mapping;
  if (mesh.get_property_handle(mapping, "TextureMapping")) texture_names = mesh.property(mapping);
  std::map<int, int> texture_of_index;  // OpenMesh texture index -> soup texture (or -1 if unreadable)
  auto texture_for = [&](int index) {
    auto found = texture_of_index.find(index);
    if (found != texture_of_index.end()) return found->second;
    int result = -1;
    auto name = texture_names.find(index);
    if (name != texture_names.end()) {
      const std::filesystem::path file = path.parent_path() / name->second;
      try {
        soup.textures.push_back(read_texture(file));
        result = static_cast<int>(soup.textures.size()) - 1;
      } catch (const Error& e) {
        ++soup.stats.missing_textures;
        soup.warnings.push_back(std::string(e.what()) + "; using the material colour alone");
      }
    }
    texture_of_index[index] = result;
    return result;
  };

  // Materials are the distinct (colour, texture) pairs the faces use, numbered in order of first use.
  std::map<std::tuple<float, float, float, int>, int> material_of;
  auto material_for = [&](OpenMesh::FaceHandle fh) {
    std::array<float, 3> color{1, 1, 1};
    if (face_color) {
      const auto c = mesh.color(fh);
      color = {c[0], c[1], c[2]};
    }
    const int tex_index = halfedge_uv ? mesh.texture_index(fh) : 0;
    const int texture = texture_names.empty() ? -1 : texture_for(tex_index);
    const auto key = std::make_tuple(color[0], color[1], color[2], texture);
    auto found = material_of.find(key);
    if (found != material_of.end()) return found->second;
    Material material;
    material.name = "material " + std::to_string(soup.materials.size());
    material.base_color_factor = color;
    material.texture = texture;
    soup.materials.push_back(material);
    return material_of[key] = static_cast<int>(soup.materials.size()) - 1;
  };

  const bool with_uv = halfedge_uv || vertex_uv;
  soup.corners.reserve(mesh.n_faces() * 3);
  if (with_uv) soup.uvs.reserve(mesh.n_faces() * 3);
  for (const auto fh : mesh.faces()) {
    std::vector<OpenMesh::HalfedgeHandle> ring;
    for (const auto heh : mesh.fh_range(fh)) ring.push_back(heh);
    if (ring.size() < 3) continue;
    const int material = material_for(fh);
    auto corner = [&](OpenMesh::HalfedgeHandle heh) {
      const auto vh = mesh.to_vertex_handle(heh);
      const auto& p = mesh.point(vh);
      soup.corners.push_back({p[0], p[1], p[2]});
      if (with_uv) {
        const auto t = halfedge_uv ? mesh.texcoord2D(heh) : mesh.texcoord2D(vh);
        soup.uvs.push_back({t[0], 1.0f - t[1]});  // OBJ/PLY v points up; the soup's v points down
      }
    };
    for (std::size_t i = 1; i + 1 < ring.size(); ++i) {  // fan around the first corner
      corner(ring[0]);
      corner(ring[i]);
      corner(ring[i + 1]);
      soup.material.push_back(material);
    }
  }
  if (soup.materials.empty()) soup.materials.push_back(Material{"default", {1, 1, 1}, -1});
  return soup;
}

}  // namespace vxp::detail
