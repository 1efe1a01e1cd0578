# The simplify-proxy stage: an enclosing, simplified proxy mesh (OpenVDB meshing, OpenMesh decimation).
add_library(vxp_proxy STATIC enclosing_proxy.cpp)
target_include_directories(vxp_proxy PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(vxp_proxy SYSTEM PRIVATE $<TARGET_PROPERTY:OpenMeshCore,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(vxp_proxy PUBLIC vxp_formats PRIVATE vxp_voxelize OpenMeshCore OpenMeshTools OpenVDB::openvdb
                                                           TBB::tbb glm::glm vxp_warnings)
