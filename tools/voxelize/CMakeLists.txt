# The voxelize stage: conservative surface voxelization into OpenVDB grids, and the .vdb file between stages.
add_library(vxp_voxelize STATIC voxelize.cpp surface_voxelizer.cpp solid_fill.cpp voxel_vdb.cpp)
target_include_directories(vxp_voxelize PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vxp_voxelize
  PUBLIC vxp_mesh_import vxp_formats vxp_tool_common OpenVDB::openvdb TBB::tbb glm::glm nlohmann_json::nlohmann_json
  PRIVATE vxp_warnings)
