# The simplify-proxy stage: an enclosing proxy mesh for every level (OpenVDB meshing of the coarse levels,
# enclosure-keeping decimation on OpenMesh, tightening of the finer ones), its exact check and its gap measure.
add_library(vxp_proxy STATIC
  level_occupancy.cpp
  enclosure_check.cpp
  enclosing_decimation.cpp
  enclosing_proxy.cpp
  proxy_tightening.cpp
  proxy_gap.cpp
  level_proxies.cpp
  proxy_stage.cpp)
target_include_directories(vxp_proxy PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(vxp_proxy SYSTEM PRIVATE $<TARGET_PROPERTY:OpenMeshCore,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(vxp_proxy PUBLIC vxp_formats OpenVDB::openvdb TBB::tbb glm::glm
                                PRIVATE OpenMeshCore OpenMeshTools vxp_warnings)

# The gap of any package's proxies, level by level (before/after comparisons, docs/BENCHMARKS.md).
add_executable(vxp-proxy-gap proxy_gap_main.cpp)
target_link_libraries(vxp-proxy-gap PRIVATE vxp_proxy vxp_warnings)
