// A scene file's objects in the runtime: one VoxelObject per package (its instances share the GPU data),
// one MeshObject per mesh instance, and the runtime Scene of any frame (moving instances moved, streamed
// packages' points dropped so that the frame uploads them again).
#pragma once

#include <memory>
#include <vector>

#include "tools/render/scene_file.h"
#include "vxp/runtime/mesh_object.h"
#include "vxp/runtime/renderer.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp {

class LoadedScene {
 public:
  // Opens every package and reads every mesh; needs a current GL context. Throws what VoxelObject and
  // load_reference_mesh throw, with the scene file named.
  explicit LoadedScene(SceneDescription description);

  const SceneDescription& description() const { return description_; }
  // The scene at `frame`. The pointers stay valid while this LoadedScene lives.
  Scene at_frame(int frame);
  // Of every instance at frame 0 (for a default camera), world.
  Sphere bounds() const;
  // The lights of the description in view space for `camera` (the renderer's convention).
  std::vector<DirectionalLight> view_lights(const Camera& camera) const;
  const std::vector<std::unique_ptr<VoxelObject>>& packages() const { return packages_; }

 private:
  SceneDescription description_;
  std::vector<std::unique_ptr<VoxelObject>> packages_;
  std::vector<std::unique_ptr<MeshObject>> meshes_;  // one per mesh instance
};

}  // namespace vxp
