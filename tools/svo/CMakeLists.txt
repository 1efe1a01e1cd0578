# The octree stages: build-svo, extract-lod-points, bake-lookup (what they compute and write).
add_library(vxp_svo STATIC sparse_voxel_octree.cpp package_sections.cpp)
target_include_directories(vxp_svo PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vxp_svo PUBLIC vxp_formats glm::glm PRIVATE TBB::tbb vxp_warnings)
