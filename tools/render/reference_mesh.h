// The `mesh` mode's reference: the source triangles of a package, read with the importer the voxelizer uses
// (so both see the same triangles, node transforms and colours), coloured per corner by the material's base
// colour, texture and vertex colour as the voxelizer samples them, and shaded with the file's own normals where it
// has them (glTF NORMAL, OBJ vn, PLY nx ny nz; smooth welded normals where it has none).
#pragma once

#include <filesystem>

#include "vxp/runtime/mesh_object.h"

namespace vxp {

struct TriangleSoup;

// Throws what import_mesh throws (vxp::Error bad_input / environment naming the file).
MeshData load_reference_mesh(const std::filesystem::path& path);
// The same from triangles already imported (or built in a test).
MeshData reference_mesh_of(const TriangleSoup& soup);

}  // namespace vxp
