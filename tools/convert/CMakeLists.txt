# vxp convert: every stage streamed into one package write (convert.h), and the provenance record that lets a
# batch skip up-to-date packages (provenance.h).
add_library(vxp_convert STATIC convert.cpp provenance.cpp)
target_include_directories(vxp_convert PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vxp_convert
  PUBLIC vxp_package_stages vxp_mesh_import vxp_tool_common nlohmann_json::nlohmann_json
  PRIVATE xxhash::xxhash TBB::tbb vxp_warnings)
