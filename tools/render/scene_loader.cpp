#include "tools/render/scene_loader.h"

#include <map>
#include <optional>

#include "tools/render/reference_mesh.h"
#include "vxp/formats/error.h"

namespace vxp {

LoadedScene::LoadedScene(SceneDescription description) : description_(std::move(description)) {
  for (const ScenePackage& p : description_.packages) {
    try {
      packages_.push_back(std::make_unique<VoxelObject>(p.path));
    } catch (const Error& e) {
      throw Error(e.kind(), description_.file.string() + ": packages." + p.name + ": " + e.what());
    }
  }
  std::map<std::size_t, MeshData> data;  // each mesh file read once, however many instances it has
  for (const SceneMeshInstance& instance : description_.mesh_instances) {
    if (!data.count(instance.mesh)) {
      const SceneMesh& mesh = description_.meshes[instance.mesh];
      try {
        data[instance.mesh] = load_reference_mesh(mesh.path);
      } catch (const Error& e) {
        throw Error(e.kind(), description_.file.string() + ": meshes." + mesh.name + ": " + e.what());
      }
    }
    meshes_.push_back(std::make_unique<MeshObject>(data[instance.mesh], instance.placement.at_frame(0)));
  }
}

Scene LoadedScene::at_frame(int frame) {
  Scene scene;
  scene.voxels.reserve(description_.instances.size());
  for (const SceneInstance& i : description_.instances) {
    VoxelInstance v(packages_[i.package].get());
    v.transform = i.placement.at_frame(frame);
    v.id = i.id;
    v.tint = i.tint;
    scene.voxels.push_back(v);
  }
  for (std::size_t k = 0; k < description_.packages.size(); ++k)
    if (description_.packages[k].streamed) packages_[k]->drop_points();
  for (std::size_t k = 0; k < meshes_.size(); ++k) {
    const ScenePlacement& placement = description_.mesh_instances[k].placement;
    if (placement.dynamic()) meshes_[k]->set_placement(placement.at_frame(frame));
    scene.meshes.push_back(meshes_[k].get());
  }
  return scene;
}

Sphere LoadedScene::bounds() const {
  std::optional<Sphere> all;
  auto grow = [&](const Sphere& s) { all = all ? enclose(*all, s) : s; };
  for (const SceneInstance& i : description_.instances) {
    VoxelInstance v(packages_[i.package].get());
    v.transform = i.placement.at_frame(0);
    grow(v.source_bounds());
  }
  for (const auto& mesh : meshes_) grow(mesh->bounds());
  return all.value_or(Sphere{});
}

std::vector<DirectionalLight> LoadedScene::view_lights(const Camera& camera) const {
  std::vector<DirectionalLight> lights;
  const glm::dmat4 view = view_rotation(camera);
  for (const SceneLight& light : description_.lights)
    lights.push_back({glm::vec3(glm::dvec3(view * glm::dvec4(light.direction, 0))), light.colour});
  return lights;
}

}  // namespace vxp
