// The voxelize stage's output file: OpenVDB grids surface / normal / uv / albedo / material plus file metadata
// recording the grid transform exactly (see voxelize.h).
#include <sys/resource.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include <span>

#include <openvdb/io/File.h>

#include "tools/common/atomic_output.h"
#include "tools/voxelize/voxelize.h"
#include "vxp/formats/error.h"

namespace vxp {
namespace {

openvdb::math::Transform::Ptr index_to_object(const GridTransform& grid) {
  // VDB voxel centres sit at integer index coordinates; voxel (i, j, k) is the cell [origin + ijk s, origin + (ijk+1)
  // s).
  auto transform = openvdb::math::Transform::createLinearTransform(grid.voxel_size);
  transform->postTranslate(openvdb::Vec3d(grid.origin[0], grid.origin[1], grid.origin[2]) + 0.5 * grid.voxel_size);
  return transform;
}

template <typename GridT>
typename GridT::Ptr find_grid(const openvdb::GridPtrVecPtr& grids, const std::filesystem::path& path, const char* name,
                              bool required = true) {
  for (const auto& grid : *grids)
    if (grid && grid->getName() == name) {
      auto typed = openvdb::gridPtrCast<GridT>(grid);
      if (!typed)
        throw_bad_input(path, std::string("grid '") + name + "'",
                        "is a " + grid->type() + ", expected " + GridT::gridType());
      return typed;
    }
  if (!required) return nullptr;
  throw_bad_input(path, std::string("grid '") + name + "'", "missing (not a file written by 'vxp voxelize'?)");
}

template <typename T>
T find_meta(const openvdb::MetaMap& meta, const std::filesystem::path& path, const char* name) {
  const auto item = meta[name];
  if (!item) throw_bad_input(path, std::string("metadata '") + name + "'", "missing");
  const auto typed = std::dynamic_pointer_cast<const openvdb::TypedMetadata<T>>(item);
  if (!typed)
    throw_bad_input(path, std::string("metadata '") + name + "'",
                    "is a " + item->typeName() + ", expected " + openvdb::TypedMetadata<T>::staticTypeName());
  return typed->value();
}

// openvdb::io::File::write ignores the state of its stream after writing, so a full disk left a truncated .vdb
// that was renamed into place (found in hardening, issue 8). This writes the same bytes (Archive::write, seekable,
// exactly what File::write does) into a stream of ours and checks it after the last byte is flushed.
class CheckedVdbWriter : public openvdb::io::Archive {
 public:
  void write_file(const std::filesystem::path& file, const openvdb::GridCPtrVec& grids, const openvdb::MetaMap& meta,
                  const std::filesystem::path& target) const {
    std::ofstream out(file, std::ios_base::out | std::ios_base::binary | std::ios_base::trunc);
    if (!out)
      throw_environment(target, std::string("cannot open the OpenVDB file for writing: ") + std::strerror(errno));
    errno = 0;
    Archive::write(out, grids, /*seekable=*/true, meta);
    out.close();
    if (out.fail())
      throw_environment(target, std::string("cannot write the OpenVDB file: ") +
                                    (errno ? std::strerror(errno) : "the write failed (disk full?)"));
  }
};

}  // namespace

void write_voxel_vdb(const std::filesystem::path& path, const VoxelGridSet& set) {
  openvdb::initialize();
  const auto transform = index_to_object(set.grid);
  openvdb::GridPtrVec grids;
  auto add = [&](const openvdb::GridBase::Ptr& grid, const char* name, openvdb::VecType vec_type, bool vector) {
    if (!grid) throw Error(ErrorKind::usage, std::string("write_voxel_vdb: grid '") + name + "' is null");
    grid->setName(name);
    grid->setTransform(transform->copy());
    if (vector) grid->setVectorType(vec_type);
    grids.push_back(grid);
  };
  add(set.surface, "surface", openvdb::VEC_INVARIANT, false);
  add(set.normal, "normal", openvdb::VEC_COVARIANT_NORMALIZE, true);
  add(set.uv, "uv", openvdb::VEC_INVARIANT, true);
  add(set.albedo, "albedo", openvdb::VEC_INVARIANT, true);
  add(set.material, "material", openvdb::VEC_INVARIANT, false);
  if (set.centroid) add(set.centroid, "centroid", openvdb::VEC_CONTRAVARIANT_RELATIVE, true);

  openvdb::MetaMap meta;
  meta.insertMeta("vxp_level", openvdb::Int32Metadata(static_cast<std::int32_t>(set.grid.finest_level)));
  meta.insertMeta("vxp_origin",
                  openvdb::Vec3DMetadata(openvdb::Vec3d(set.grid.origin[0], set.grid.origin[1], set.grid.origin[2])));
  meta.insertMeta("vxp_voxel_size", openvdb::DoubleMetadata(set.grid.voxel_size));
  meta.insertMeta("vxp_bounds_min",
                  openvdb::Vec3DMetadata(openvdb::Vec3d(set.bounds_min[0], set.bounds_min[1], set.bounds_min[2])));
  meta.insertMeta("vxp_bounds_max",
                  openvdb::Vec3DMetadata(openvdb::Vec3d(set.bounds_max[0], set.bounds_max[1], set.bounds_max[2])));
  meta.insertMeta("vxp_source", openvdb::StringMetadata(set.source));
  meta.insertMeta("vxp_parameters", openvdb::StringMetadata(set.parameters.dump()));
  meta.insertMeta("vxp_albedo_space", openvdb::StringMetadata("linear"));
  if (!set.materials.empty()) {
    const auto text = encode_materials(set.materials);
    meta.insertMeta("vxp_materials",
                    openvdb::StringMetadata(std::string(reinterpret_cast<const char*>(text.data()), text.size())));
  }
  meta.insertMeta("vxp_uv_convention", openvdb::StringMetadata("glTF: origin at the image's top-left, v down"));

  write_atomically(path, [&](const std::filesystem::path& temporary) {
    try {
      CheckedVdbWriter().write_file(temporary, openvdb::GridCPtrVec(grids.begin(), grids.end()), meta, path);
    } catch (const openvdb::Exception& e) {
      throw_environment(path, std::string("cannot write the OpenVDB file: ") + e.what());
    }
  });
}

VoxelGridSet read_voxel_vdb(const std::filesystem::path& path) {
  openvdb::initialize();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw_bad_input(path, "", "no such file");
  openvdb::GridPtrVecPtr grids;
  openvdb::MetaMap::Ptr meta;
  try {
    openvdb::io::File file(path.string());
    file.open(false);
    grids = file.getGrids();
    meta = file.getMetadata();
    file.close();
  } catch (const openvdb::Exception& e) {
    throw_bad_input(path, "", std::string("not a readable OpenVDB file: ") + e.what());
  }
  VoxelGridSet set;
  set.surface = find_grid<openvdb::MaskGrid>(grids, path, "surface");
  set.normal = find_grid<openvdb::Vec3SGrid>(grids, path, "normal");
  set.uv = find_grid<openvdb::Vec3SGrid>(grids, path, "uv");
  set.albedo = find_grid<openvdb::Vec3SGrid>(grids, path, "albedo");
  set.material = find_grid<openvdb::Int32Grid>(grids, path, "material");
  set.centroid = find_grid<openvdb::Vec3SGrid>(grids, path, "centroid", /*required=*/false);
  const int level = find_meta<std::int32_t>(*meta, path, "vxp_level");
  if (level < 1 || level > 30) throw_bad_input(path, "metadata 'vxp_level'", "out of range: " + std::to_string(level));
  set.grid.finest_level = static_cast<std::uint32_t>(level);
  const auto origin = find_meta<openvdb::Vec3d>(*meta, path, "vxp_origin");
  set.grid.origin = {origin[0], origin[1], origin[2]};
  set.grid.voxel_size = find_meta<double>(*meta, path, "vxp_voxel_size");
  if (!(set.grid.voxel_size > 0)) throw_bad_input(path, "metadata 'vxp_voxel_size'", "not positive");
  const auto bmin = find_meta<openvdb::Vec3d>(*meta, path, "vxp_bounds_min");
  const auto bmax = find_meta<openvdb::Vec3d>(*meta, path, "vxp_bounds_max");
  set.bounds_min = {bmin[0], bmin[1], bmin[2]};
  set.bounds_max = {bmax[0], bmax[1], bmax[2]};
  set.source = find_meta<std::string>(*meta, path, "vxp_source");
  const std::string parameters = find_meta<std::string>(*meta, path, "vxp_parameters");
  set.parameters = nlohmann::json::parse(parameters, nullptr, false);
  if (set.parameters.is_discarded()) throw_bad_input(path, "metadata 'vxp_parameters'", "not JSON");
  if ((*meta)["vxp_materials"]) {  // optional: a source without glTF materials has none
    const std::string text = find_meta<std::string>(*meta, path, "vxp_materials");
    const auto bytes = std::as_bytes(std::span(text.data(), text.size()));
    const auto parsed = nlohmann::json::parse(text, nullptr, false);
    const std::uint64_t count = parsed.is_object() && parsed.contains("materials") && parsed["materials"].is_array()
                                    ? parsed["materials"].size()
                                    : 0;
    set.materials = decode_materials(bytes, count, path.string() + ": metadata 'vxp_materials'");
  }
  return set;
}

std::uint64_t peak_rss_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<std::uint64_t>(usage.ru_maxrss) * 1024;
}

}  // namespace vxp
