# tools/: the offline stages (each a library that tests call) and the `vxp` command line over them.

# Helpers every tool shares: progress bars, atomic output files.
add_library(vxp_tool_common STATIC common/progress.cpp common/atomic_output.cpp common/heap_settings.cpp common/interrupt.cpp common/package_update.cpp)
target_include_directories(vxp_tool_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vxp_tool_common PUBLIC vxp_formats PRIVATE vxp_warnings)

add_library(vxp_inspect STATIC inspect/inspect.cpp)
target_link_libraries(vxp_inspect PUBLIC vxp_formats vxp_tool_common OpenMeshCore PRIVATE vxp_warnings)
# OpenMesh's imported target does not mark its headers as system headers; keep their warnings out.
target_include_directories(vxp_inspect SYSTEM PRIVATE $<TARGET_PROPERTY:OpenMeshCore,INTERFACE_INCLUDE_DIRECTORIES>)

# OpenMesh's VectorT leaves its components uninitialized by design; GCC 12 reports that when a colour
# property grows inside our functions (request_vertex_colors + add_vertex; the importer's add_vertex overrides
# under ASan). Nothing of ours is uninitialized. GCC only: clang does not know the option (the fuzz build).
set(VXP_OPENMESH_COLOR_FLAGS $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized> CACHE INTERNAL "")
add_subdirectory(mesh_import)
add_subdirectory(voxelize)
add_subdirectory(lookup)
add_subdirectory(svo)
add_subdirectory(proxy)
add_subdirectory(render)
add_subdirectory(convert)
add_subdirectory(batch)
add_subdirectory(bench)

add_executable(vxp
  cli/main.cpp
  cli/command_inspect.cpp
  cli/command_voxelize.cpp
  cli/command_convert.cpp
  cli/command_batch.cpp
  cli/batch_cli.cpp
  cli/command_package_stages.cpp
  cli/command_render.cpp
  cli/stage_options.cpp
  cli/command_bench.cpp)
target_link_libraries(vxp PRIVATE vxp_batch)
target_link_libraries(vxp PRIVATE vxp_inspect vxp_package_stages vxp_voxelize vxp_runtime vxp_render_tools vxp_bench vxp_tool_common CLI11::CLI11 vxp_warnings)
# vxp bench --plot runs scripts/plot-bench from the source tree.
target_compile_definitions(vxp PRIVATE VXP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(TARGETS vxp)

set_source_files_properties(inspect/inspect.cpp PROPERTIES COMPILE_OPTIONS "${VXP_OPENMESH_COLOR_FLAGS}")
