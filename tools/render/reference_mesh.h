// The `mesh` mode's reference: the source triangles of a package, read with the importer the voxelizer uses (so
// both see the same triangles, node transforms and colours), coloured as the voxelizer colours them (base colour
// factor x vertex colour per corner, x the base-colour texture sampled per fragment at the interpolated uv), cut
// where a MASK material's alpha (factor x texture x vertex colour) is below its cutoff, as the voxelizer cuts it,
// and shaded with the file's own normals where it has them (glTF NORMAL, OBJ vn, PLY nx ny nz; smooth welded
// normals where it has none) and the glTF metallic-roughness materials the package carries (the same BRDF).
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
