# Headless rendering for the command line and tests: image output (OpenImageIO), the `mesh` reference from a
# source mesh, and the error of a frame against a reference.
add_library(vxp_render_tools STATIC frame_output.cpp reference_mesh.cpp frame_comparison.cpp scene_file.cpp
  scene_loader.cpp)
target_include_directories(vxp_render_tools PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vxp_render_tools
  PUBLIC vxp_runtime nlohmann_json::nlohmann_json
  PRIVATE vxp_mesh_import vxp_tool_common vxp_openimageio vxp_warnings)
