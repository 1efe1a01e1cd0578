# vxp_formats: the package format. Knows bytes only: no GL, no mesh libraries.
add_library(vxp_formats STATIC
  src/codec.cpp
  src/coarse_occupancy.cpp
  src/error.cpp
  src/lod_points.cpp
  src/lod_points_codec.cpp
  src/lookup_pages.cpp
  src/materials.cpp
  src/mapped_file.cpp
  src/metadata.cpp
  src/occupancy_code.cpp
  src/package_layout.cpp
  src/package_reader.cpp
  src/package_writer.cpp
  src/proxy_mesh.cpp
  src/surface_offsets.cpp
  src/zstd_stream.cpp)
add_library(vxp::formats ALIAS vxp_formats)
set_target_properties(vxp_formats PROPERTIES EXPORT_NAME formats)
target_include_directories(vxp_formats PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vxp_formats PUBLIC nlohmann_json::nlohmann_json glm::glm
                                  PRIVATE zstd::libzstd_shared xxhash::xxhash $<BUILD_INTERFACE:vxp_warnings>)
install(TARGETS vxp_formats EXPORT vxpTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
configure_file(version.h.in "${CMAKE_CURRENT_BINARY_DIR}/include/vxp/version.h" @ONLY)
target_include_directories(vxp_formats PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/include/vxp/version.h" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vxp)
