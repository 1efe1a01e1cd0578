// OBJ, PLY, STL and OFF through OpenMesh's readers. An importer wrapper sees every face as the reader
// delivers it, so an index out of range becomes an error naming the face instead of OpenMesh's silent skip.
// Vertex colours: OBJ's through OpenMesh, PLY's from the walk ply_check makes anyway (OpenMesh keeps 8 bits and
// reads ushort colours modulo 256).
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/importer/ImporterT.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include "tools/mesh_import/file_problem.h"
#include "tools/mesh_import/import_internal.h"
#include "tools/mesh_import/ply_check.h"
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
  CheckingImporter(Mesh& mesh, bool one_based, std::uintmax_t file_bytes)
      : ImporterT<Mesh>(mesh), mesh_(mesh), one_based_(one_based), file_bytes_(file_bytes) {}

  // Found in hardening (issue 8): OpenMesh's readers trust the counts of a header. "OFF\n353535235358 6 0"
  // (assimp's invalid/OutOfMemory.off) made the OFF reader reserve and then add vertices past the end of the file
  // until memory ran out. Every vertex and face takes at least a byte of the file, so neither the reservation nor
  // the elements added may exceed the file's size; past it the read stops (TooManyElements) as bad input.
  struct TooManyElements {};
  void reserve(unsigned int nV, unsigned int nE, unsigned int nF) override {
    auto cap = [&](unsigned int n) { return static_cast<unsigned int>(std::min<std::uintmax_t>(n, file_bytes_)); };
    ImporterT<Mesh>::reserve(cap(nV), cap(nE), cap(nF));
  }
  OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3f& p) override {
    return count_vertex(), ImporterT::add_vertex(p);
  }
  OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3d& p) override {
    return count_vertex(), ImporterT::add_vertex(p);
  }
  OpenMesh::VertexHandle add_vertex() override { return count_vertex(), ImporterT::add_vertex(); }
  bool too_many_elements() const { return too_many_; }

  // Found by fuzz_mesh_openmesh (issue 8): OpenMesh's OBJ reader passes handle -1 for a corner it could not parse
  // ("f 5/1/1 6/2/1 \xb8 8/3/1") and for a face the importer refused, and ImporterT writes the property at index
  // -1 (heap out of bounds). Attributes of an element that does not exist are dropped here.
  bool valid(OpenMesh::VertexHandle h) const { return h.idx() >= 0 && std::size_t(h.idx()) < mesh_.n_vertices(); }
  bool valid(OpenMesh::FaceHandle h) const { return h.idx() >= 0 && std::size_t(h.idx()) < mesh_.n_faces(); }
  bool valid(OpenMesh::HalfedgeHandle h) const { return h.idx() >= 0 && std::size_t(h.idx()) < mesh_.n_halfedges(); }
  void set_normal(OpenMesh::VertexHandle h, const OpenMesh::Vec3f& x) override {
    if (valid(h)) ImporterT<Mesh>::set_normal(h, x);
  }
  void set_normal(OpenMesh::VertexHandle h, const OpenMesh::Vec3d& x) override {
    if (valid(h)) ImporterT<Mesh>::set_normal(h, x);
  }
  void set_color(OpenMesh::VertexHandle h, const OpenMesh::Vec3uc& x) override {
    if (valid(h)) ImporterT<Mesh>::set_color(h, x);
  }
  void set_color(OpenMesh::VertexHandle h, const OpenMesh::Vec4uc& x) override {
    if (valid(h)) ImporterT<Mesh>::set_color(h, x);
  }
  void set_color(OpenMesh::VertexHandle h, const OpenMesh::Vec3f& x) override {
    if (valid(h)) ImporterT<Mesh>::set_color(h, x);
  }
  void set_color(OpenMesh::VertexHandle h, const OpenMesh::Vec4f& x) override {
    if (valid(h)) ImporterT<Mesh>::set_color(h, x);
  }
  void set_texcoord(OpenMesh::VertexHandle h, const OpenMesh::Vec2f& x) override {
    if (valid(h)) ImporterT<Mesh>::set_texcoord(h, x);
  }
  void set_texcoord(OpenMesh::VertexHandle h, const OpenMesh::Vec3f& x) override {
    if (valid(h)) ImporterT<Mesh>::set_texcoord(h, x);
  }
  void set_texcoord(OpenMesh::HalfedgeHandle h, const OpenMesh::Vec2f& x) override {
    if (valid(h)) ImporterT<Mesh>::set_texcoord(h, x);
  }
  void set_texcoord(OpenMesh::HalfedgeHandle h, const OpenMesh::Vec3f& x) override {
    if (valid(h)) ImporterT<Mesh>::set_texcoord(h, x);
  }
  void add_face_texcoords(OpenMesh::FaceHandle f, OpenMesh::VertexHandle v,
                          const std::vector<OpenMesh::Vec2f>& x) override {
    if (valid(f) && valid(v)) ImporterT<Mesh>::add_face_texcoords(f, v, x);
  }
  void add_face_texcoords(OpenMesh::FaceHandle f, OpenMesh::VertexHandle v,
                          const std::vector<OpenMesh::Vec3f>& x) override {
    if (valid(f) && valid(v)) ImporterT<Mesh>::add_face_texcoords(f, v, x);
  }
  void set_face_texindex(OpenMesh::FaceHandle f, int id) override {
    if (valid(f)) ImporterT<Mesh>::set_face_texindex(f, id);
  }
  void set_normal(OpenMesh::FaceHandle h, const OpenMesh::Vec3f& x) override {
    if (valid(h)) ImporterT<Mesh>::set_normal(h, x);
  }
  void set_normal(OpenMesh::FaceHandle h, const OpenMesh::Vec3d& x) override {
    if (valid(h)) ImporterT<Mesh>::set_normal(h, x);
  }
  void set_color(OpenMesh::FaceHandle h, const OpenMesh::Vec3uc& x) override {
    if (valid(h)) ImporterT<Mesh>::set_color(h, x);
  }
  void set_color(OpenMesh::FaceHandle h, const OpenMesh::Vec4uc& x) override {
    if (valid(h)) ImporterT<Mesh>::set_color(h, x);
  }
  void set_color(OpenMesh::FaceHandle h, const OpenMesh::Vec3f& x) override {
    if (valid(h)) ImporterT<Mesh>::set_color(h, x);
  }
  void set_color(OpenMesh::FaceHandle h, const OpenMesh::Vec4f& x) override {
    if (valid(h)) ImporterT<Mesh>::set_color(h, x);
  }

  OpenMesh::FaceHandle add_face(const VHandles& indices) override {
    const std::uint64_t face = faces_seen_++;
    if (faces_seen_ > file_bytes_) {
      too_many_ = true;
      throw TooManyElements{};
    }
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
    // A non-manifold face gets new vertices (ImporterT copies the point and nothing else): remember whose.
    const std::size_t before = mesh_.n_vertices();
    const OpenMesh::FaceHandle face_handle = ImporterT<Mesh>::add_face(indices);
    for (std::size_t k = 0; before + k < mesh_.n_vertices() && k < indices.size(); ++k)
      copy_of_.push_back({static_cast<int>(before + k), indices[k].idx()});
    return face_handle;
  }

  // (new vertex, the file's vertex it copies), in order of creation.
  const std::vector<std::pair<int, int>>& copies() const { return copy_of_; }

  const std::optional<std::string>& bad_index() const { return bad_index_; }
  std::uintmax_t file_bytes() const { return file_bytes_; }
  std::uint64_t degenerate() const { return degenerate_; }

 private:
  Mesh& mesh_;
  bool one_based_;
  std::uintmax_t file_bytes_;
  std::uint64_t faces_seen_ = 0;
  std::uint64_t degenerate_ = 0;
  std::uint64_t vertices_seen_ = 0;
  bool too_many_ = false;
  std::optional<std::string> bad_index_;
  std::vector<std::pair<int, int>> copy_of_;

  void count_vertex() {
    if (++vertices_seen_ > file_bytes_) {
      too_many_ = true;
      throw TooManyElements{};
    }
  }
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

// OpenMesh's OFF reader trusts every count in the file. It reserves and loops over the header's vertex and face
// counts even after the file has ended ("OFF\n4000000000 4000000000 0" with three vertices hung; assimp's
// invalid/OutOfMemory.off ran out of memory), and it pushes as many corner indices as a face's count says before
// the importer sees the face: "4 4 5 7 61 -3.1-e2" has a next face whose count "-3" reads as 4294967293 corners,
// and that ended in bad_alloc (found by fuzz_mesh_openmesh, issue 8). So the file is walked here first, with the
// same extractions in the same order as OpenMesh 9's read_ascii / read_binary (so this reads each count exactly
// where OpenMesh will), and every count is checked against the bytes that remain: a vertex or a face takes at least
// one byte, a corner two in ASCII (a separator and a digit) and four in binary. An element that does not parse
// where OpenMesh expects it is reported too: past it OpenMesh would read garbage. The walk costs a second parse of
// the file and a copy of it in memory. Returns nothing when the file is consistent, or when its first line is not one
// OpenMesh reads
// ([ST][C][N]OFF [BINARY]; OpenMesh then refuses the file itself).
std::optional<FileProblem> off_problem(const std::filesystem::path& path, std::uintmax_t file_bytes) {
  // The file is read into memory: tellg on an ifstream costs a system call (50x slower than the parse itself).
  std::string bytes = file_contents(path);
  file_bytes = std::min<std::uintmax_t>(file_bytes, bytes.size());
  std::istringstream in(std::move(bytes));
  std::string first;
  if (!std::getline(in, first)) return std::nullopt;
  // The first line as OpenMesh's can_u_read takes it apart. In ASCII, vertex colours and texture coordinates are on
  // the rest of each vertex line, which OpenMesh reads with getline, and so is a face's colour (C).
  std::size_t p = 0;
  const bool texcoord = first.compare(0, 2, "ST") == 0;
  if (texcoord) p += 2;
  const bool color = p < first.size() && first[p] == 'C';
  if (color) ++p;
  const bool normal = p < first.size() && first[p] == 'N';
  if (normal) ++p;
  if (first.size() < p + 3 || first.compare(p, 3, "OFF") != 0) return std::nullopt;  // 4OFF, nOFF: refused
  const bool binary = first.size() >= p + 10 && first.compare(p + 4, 6, "BINARY") == 0;

  auto left = [&]() -> std::uintmax_t {  // bytes after the read position
    const std::streamoff at = in.tellg();
    return at < 0 ? 0 : file_bytes - std::min<std::uintmax_t>(static_cast<std::uintmax_t>(at), file_bytes);
  };
  auto found_at = [&](std::streamoff at) {  // what the file holds at `at`, for a message
    in.clear();
    in.seekg(at);
    std::string token;
    return in >> token ? quoted(token) : std::string("the end of the file");
  };
  auto read_u32 = [&](unsigned int& value) {  // binary: little-endian, as OpenMesh's readValue (not the spec's)
    unsigned char b[4];
    if (!in.read(reinterpret_cast<char*>(b), 4)) return false;
    value = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<unsigned int>(b[3]) << 24);
    return true;
  };

  unsigned int vertices = 0, faces = 0, edges = 0;
  if (binary) {
    if (!read_u32(vertices) || !read_u32(faces) || !read_u32(edges))
      return FileProblem{"header", "the file ends before the vertex, face and edge counts"};
  } else {
    const std::streamoff at = in.tellg();
    if (!(in >> vertices >> faces >> edges))
      return FileProblem{"header",
                         "expected the vertex, face and edge counts (each below 2^32), found " + found_at(at)};
  }
  if (vertices > file_bytes || faces > file_bytes - vertices)
    return FileProblem{"header", "the header claims " + std::to_string(vertices) + " vertices and " +
                                     std::to_string(faces) + " faces; the file has " + std::to_string(file_bytes) +
                                     " bytes"};

  // Vertices. ASCII: 3 numbers, 3 more with N, then the rest of the line. Binary: 4-byte values, as OpenMesh reads
  // them with the options import_openmesh passes (integer colours without alpha): the position, the normal (N),
  // the colour (C: 3), the texture coordinate (ST: 2).
  const int numbers = normal ? 6 : 3;
  const int binary_values = 3 + (normal ? 3 : 0) + (color ? 3 : 0) + (texcoord ? 2 : 0);
  const std::string expected_vertex =
      binary ? std::to_string(binary_values) + " 4-byte values"
             : (normal ? "6 numbers (position and normal)" : "3 coordinates") + std::string(" (numbers a float holds)");
  for (unsigned int i = 0; i < vertices && !in.eof(); ++i) {
    const std::streamoff at = in.tellg();
    bool ok = true;
    if (binary) {
      char skip[4 * 11];
      ok = static_cast<bool>(in.read(skip, 4 * binary_values));
    } else {
      float value;
      for (int k = 0; k < numbers; ++k) in >> value;
      ok = !in.fail();
      std::string rest;
      if (ok) std::getline(in, rest);  // colours, texture coordinates: OpenMesh parses this line apart
    }
    if (!ok)
      return FileProblem{
          "vertex " + std::to_string(i),
          "expected " + expected_vertex + ", found " + (binary ? std::string("the end of the file") : found_at(at))};
  }

  // Faces: a corner count, then that many vertex indices; with C, a colour (the rest of the line in ASCII, 3
  // 4-byte integers in binary).
  const std::uintmax_t corner_bytes = binary ? 4 : 2;
  for (unsigned int f = 0; f < faces; ++f) {
    const std::string where = "face " + std::to_string(f);
    const std::streamoff at = in.tellg();
    unsigned int corners = 0;
    if (binary ? !read_u32(corners) : !(in >> corners))
      return FileProblem{
          where, "expected its corner count, found " + (binary ? std::string("the end of the file") : found_at(at))};
    const std::uintmax_t after = left(), room = after / corner_bytes;
    if (corners > room) {
      const std::string text = binary ? std::to_string(corners) : found_at(at);
      return FileProblem{where, "the corner count " + text + " reads as " + std::to_string(corners) + " corners; the " +
                                    std::to_string(after) + " bytes after it hold at most " + std::to_string(room) +
                                    " (" + std::to_string(corner_bytes) + " bytes a corner)"};
    }
    for (unsigned int k = 0; k < corners; ++k) {
      const std::streamoff corner_at = in.tellg();
      unsigned int index;
      if (binary ? !read_u32(index) : !(in >> index))
        return FileProblem{where, "corner " + std::to_string(k) + " of " + std::to_string(corners) +
                                      ": expected a vertex index, found " +
                                      (binary ? std::string("the end of the file") : found_at(corner_at))};
    }
    if (color && binary) {
      char skip[12];
      if (!in.read(skip, 12))
        return FileProblem{where, "expected its colour (3 4-byte integers), found the end of the file"};
    } else if (color) {
      std::string rest;
      std::getline(in, rest);  // OpenMesh parses the colour from the rest of the line
    }
  }
  return std::nullopt;
}

// OpenMesh's OBJ reader aborts the process (assert(!vhandles.empty()), Debian builds it with assertions) on a face
// whose first corner has no vertex index, "f /42//57 90//57 89//57" (found by fuzz_mesh_openmesh, issue 8). Every
// corner of a face line must start with its vertex index. OpenMesh trims a line before it reads the keyword, so a
// face line may start with white space (" f /1/4 6//4 2//4" aborted it too: found by fuzz_mesh_openmesh, issue 25).
// Returns the first offending line, or nothing. Notes on the way what OpenMesh skips silently (ObjScan).
struct ObjScan {
  std::uint64_t lines = 0, points = 0;  // l and p statements
  std::vector<std::string> mtllibs;     // the material libraries named
};
std::optional<std::string> obj_face_problem(const std::filesystem::path& path, ObjScan& scan) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  for (std::uint64_t number = 1; std::getline(in, line); ++number) {
    const std::size_t start = line.find_first_not_of(" \t\r\n\v\f");
    if (start != std::string::npos && line.size() >= start + 2 &&
        std::isspace(static_cast<unsigned char>(line[start + 1]))) {
      scan.lines += line[start] == 'l';
      scan.points += line[start] == 'p';
    }
    if (start != std::string::npos && line.compare(start, 7, "mtllib ") == 0) {
      std::istringstream names(line.substr(start + 7));
      for (std::string name; names >> name;) scan.mtllibs.push_back(name);
    }
    if (start == std::string::npos || line.size() < start + 2 || line[start] != 'f' ||
        !std::isspace(static_cast<unsigned char>(line[start + 1])))
      continue;
    std::istringstream corners(line.substr(start + 2));
    for (std::string corner; corners >> corner;) {
      const char c = corner[0];
      if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+'))
        return "line " + std::to_string(number) + ": face corner '" + corner.substr(0, 40) + "' has no vertex index";
    }
  }
  return std::nullopt;
}

// What the material libraries hold that the soup does not carry: materials with a bump or normal map (bump,
// map_bump, norm) and with transparency (d or Tr below opaque, map_d), counted per newmtl. A library that cannot
// be opened is OpenMesh's to report (it reads the libraries itself).
struct MtlScan {
  std::uint64_t bump_maps = 0, transparent = 0;
};
MtlScan scan_mtllibs(const std::filesystem::path& obj, const std::vector<std::string>& names) {
  MtlScan scan;
  for (const std::string& name : names) {
    std::ifstream in(obj.parent_path() / name);
    bool bump = false, transparent = false;
    auto close_material = [&] {
      scan.bump_maps += bump;
      scan.transparent += transparent;
      bump = transparent = false;
    };
    for (std::string line; std::getline(in, line);) {
      std::istringstream words(line);
      std::string key;
      if (!(words >> key)) continue;
      std::transform(key.begin(), key.end(), key.begin(), [](unsigned char c) { return std::tolower(c); });
      double value = 1;
      if (key == "newmtl")
        close_material();
      else if (key == "bump" || key == "map_bump" || key == "norm")
        bump = true;
      else if (key == "map_d")
        transparent = true;
      else if (key == "d" && words >> value)
        transparent |= value < 1;
      else if (key == "tr" && words >> value)
        transparent |= value > 0;
    }
    close_material();
  }
  return scan;
}

}  // namespace

TriangleSoup import_openmesh(const std::filesystem::path& path, const ImportOptions& options) {
  (void)options;
  Mesh mesh;
  mesh.request_halfedge_texcoords2D();
  mesh.request_vertex_texcoords2D();
  mesh.request_face_texture_index();
  mesh.request_face_colors();
  mesh.request_vertex_colors();
  mesh.request_vertex_normals();
  mesh.request_halfedge_normals();  // OBJ's vn are per corner: ImporterT writes them to the face's halfedges
  OpenMesh::IO::Options read_options = OpenMesh::IO::Options::FaceTexCoord | OpenMesh::IO::Options::VertexTexCoord |
                                       OpenMesh::IO::Options::FaceColor | OpenMesh::IO::Options::VertexColor |
                                       OpenMesh::IO::Options::VertexNormal;
  std::string extension = path.extension().string();
  for (auto& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::error_code size_error;
  const std::uintmax_t file_bytes = std::filesystem::file_size(path, size_error);
  if (extension == ".off" && !size_error)
    if (auto problem = off_problem(path, file_bytes)) throw_bad_input(path, problem->where, problem->what);
  PlyContents ply;  // vertex colours per file vertex (linear RGBA, or none), edges
  if (extension == ".ply")
    if (auto problem = ply_problem(path, &ply)) throw_bad_input(path, problem->where, problem->what);
  ObjScan obj;
  if (extension == ".obj")
    if (auto problem = obj_face_problem(path, obj)) throw_bad_input(path, "", *problem);
  CheckingImporter importer(mesh, extension == ".obj", size_error ? 0 : file_bytes);
  bool ok = false;
  {
    QuietOpenMesh quiet;
    try {
      ok = OpenMesh::IO::IOManager().read(path.string(), importer, read_options);
    } catch (const CheckingImporter::TooManyElements&) {
      ok = false;
    }
  }
  if (importer.too_many_elements())
    throw_bad_input(path, "",
                    "the header claims more vertices or faces than the file's " +
                        std::to_string(importer.file_bytes()) + " bytes can hold");
  if (importer.bad_index()) throw_bad_input(path, "", *importer.bad_index());
  if (!ok) throw_bad_input(path, "", "OpenMesh cannot parse the file");

  TriangleSoup soup;
  soup.stats.degenerate_faces = importer.degenerate();
  if (importer.degenerate() > 0)
    soup.warnings.push_back(std::to_string(importer.degenerate()) + " faces with a repeated vertex skipped");
  // Lines and points are not voxelized: one warning per kind (issue 24).
  const std::uint64_t lines = obj.lines + ply.edges, obj_points = obj.points;
  if (lines > 0)
    soup.warnings.push_back(path.string() + ": " + std::to_string(lines) + (lines == 1 ? " line" : " lines") +
                            " skipped (only triangles are voxelized)");
  if (obj_points > 0)
    soup.warnings.push_back(path.string() + ": " + std::to_string(obj_points) +
                            (obj_points == 1 ? " point statement" : " point statements") +
                            " skipped (only triangles are voxelized)");
  if (!obj.mtllibs.empty()) {
    const MtlScan mtl = scan_mtllibs(path, obj.mtllibs);
    if (mtl.bump_maps > 0)
      soup.warnings.push_back(
          path.string() + ": " + std::to_string(mtl.bump_maps) +
          (mtl.bump_maps == 1 ? " material has a bump or normal map" : " materials have bump or normal maps") +
          ", not carried: the voxel normals are the geometry's");
    if (mtl.transparent > 0)
      soup.warnings.push_back(path.string() + ": " + std::to_string(mtl.transparent) +
                              (mtl.transparent == 1 ? " material is" : " materials are") +
                              " transparent (d, Tr or map_d), not carried: voxelized as opaque");
  }

  const bool halfedge_uv = read_options.face_has_texcoord();
  const bool vertex_uv = !halfedge_uv && read_options.vertex_has_texcoord();
  const bool face_color = read_options.face_has_color();

  // Vertex colours by vertex handle (a copied non-manifold vertex takes its original's), linear RGBA.
  std::vector<std::array<float, 4>> vertex_colours;
  if (!ply.colours.empty()) {
    vertex_colours = std::move(ply.colours);
  } else if (extension == ".obj" && read_options.vertex_has_color()) {
    // OBJ's `v x y z r g b` as OpenMesh read them (floats); colours above 1 mean a file written in 0..255.
    float most = 0;
    for (const auto vh : mesh.vertices())
      for (int c = 0; c < 3; ++c) most = std::max(most, mesh.color(vh)[c]);
    const bool bytes = most > 1.0f;
    if (bytes) soup.warnings.push_back(path.string() + ": vertex colours above 1: read as 0..255 sRGB");
    auto decode = [bytes](float c) {
      if (!bytes) return std::clamp(c, 0.0f, 1.0f);
      const float unit = std::clamp(c / 255.0f, 0.0f, 1.0f);
      return unit <= 0.04045f ? unit / 12.92f : std::pow((unit + 0.055f) / 1.055f, 2.4f);
    };
    for (const auto vh : mesh.vertices()) {
      const auto c = mesh.color(vh);
      vertex_colours.push_back({decode(c[0]), decode(c[1]), decode(c[2]), 1.0f});
    }
  }
  // OpenMesh numbers the file's vertices first, in order; copies follow (CheckingImporter::copies) and take their
  // original's attributes here.
  auto fill_copies = [&](auto& per_vertex, const auto& missing) {
    per_vertex.resize(std::max(per_vertex.size(), mesh.n_vertices()), missing);
    for (const auto& [copy, original] : importer.copies())
      if (original >= 0 && static_cast<std::size_t>(original) < per_vertex.size() &&
          static_cast<std::size_t>(copy) < per_vertex.size())
        per_vertex[copy] = per_vertex[original];
  };
  if (!vertex_colours.empty()) fill_copies(vertex_colours, std::array<float, 4>{1, 1, 1, 1});

  // The file's normals: OBJ vn per corner (halfedge normals), PLY nx ny nz and OFF's N per vertex. Where a corner's
  // normal is zero or not finite, the face's own normal.
  const bool file_normals = read_options.vertex_has_normal();
  const bool corner_normals = file_normals && extension == ".obj";
  std::vector<OpenMesh::Vec3d> vertex_normals;
  if (file_normals && !corner_normals) {
    for (const auto vh : mesh.vertices()) vertex_normals.push_back(mesh.normal(vh));
    fill_copies(vertex_normals, OpenMesh::Vec3d(0, 0, 0));
  }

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
  const bool with_colour = !vertex_colours.empty();
  soup.corners.reserve(mesh.n_faces() * 3);
  if (with_uv) soup.uvs.reserve(mesh.n_faces() * 3);
  if (with_colour) soup.colors.reserve(mesh.n_faces() * 3);
  if (file_normals) soup.normals.reserve(mesh.n_faces() * 3);
  for (const auto fh : mesh.faces()) {
    std::vector<OpenMesh::HalfedgeHandle> ring;
    for (const auto heh : mesh.fh_range(fh)) ring.push_back(heh);
    if (ring.size() < 3) continue;
    const int material = material_for(fh);
    std::array<float, 3> face_normal{0, 0, 1};
    if (file_normals) {
      const auto& a = mesh.point(mesh.to_vertex_handle(ring[0]));
      const auto& b = mesh.point(mesh.to_vertex_handle(ring[1]));
      const auto& c = mesh.point(mesh.to_vertex_handle(ring[2]));
      const OpenMesh::Vec3d n = OpenMesh::cross(b - a, c - a);
      const double length = n.norm();
      if (length > 0 && std::isfinite(length))
        face_normal = {float(n[0] / length), float(n[1] / length), float(n[2] / length)};
    }
    auto corner = [&](OpenMesh::HalfedgeHandle heh) {
      const auto vh = mesh.to_vertex_handle(heh);
      const auto& p = mesh.point(vh);
      soup.corners.push_back({p[0], p[1], p[2]});
      if (with_uv) {
        const auto t = halfedge_uv ? mesh.texcoord2D(heh) : mesh.texcoord2D(vh);
        soup.uvs.push_back({t[0], 1.0f - t[1]});  // OBJ/PLY v points up; the soup's v points down
      }
      if (with_colour) soup.colors.push_back(vertex_colours[static_cast<std::size_t>(vh.idx())]);
      if (file_normals) {
        const OpenMesh::Vec3d n =
            corner_normals ? mesh.normal(heh) : vertex_normals[static_cast<std::size_t>(vh.idx())];
        const double length = n.norm();
        if (length > 0 && std::isfinite(length))
          soup.normals.push_back({float(n[0] / length), float(n[1] / length), float(n[2] / length)});
        else
          soup.normals.push_back(face_normal);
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
