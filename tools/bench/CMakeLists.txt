# vxp bench as a library: every mode x level x size x view timed and compared with the source mesh.
add_library(vxp_bench STATIC bench.cpp bench_common.cpp scene_bench.cpp)
target_include_directories(vxp_bench PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vxp_bench PUBLIC vxp_runtime nlohmann_json::nlohmann_json
                      PRIVATE vxp_render_tools vxp_tool_common vxp_warnings)
