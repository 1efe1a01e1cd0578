# The package stages: build-svo, extract-lod-points, bake-lookup (and simplify-proxy from tools/proxy).
# vxp_svo: the octree and the sections it becomes (no OpenVDB); vxp_package_stages: the stages over files.
add_library(vxp_svo STATIC sparse_voxel_octree.cpp octree_stream.cpp level_sections.cpp package_sections.cpp)
target_include_directories(vxp_svo PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vxp_svo PUBLIC vxp_formats vxp_lookup glm::glm PRIVATE TBB::tbb vxp_warnings)

add_library(vxp_package_stages STATIC package_stages.cpp)
target_link_libraries(vxp_package_stages PUBLIC vxp_svo vxp_voxelize vxp_proxy PRIVATE vxp_warnings)
