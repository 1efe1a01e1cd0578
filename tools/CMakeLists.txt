# tools/: the offline stages (each a library that tests call) and the `vxp` command line over them.

# Helpers every tool shares: progress bars, atomic output files.
add_library(vxp_tool_common STATIC common/progress.cpp common/atomic_output.cpp common/heap_settings.cpp common/interrupt.cpp common/package_update.cpp
  common/level_bytes.cpp)
target_include_directories(vxp_tool_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vxp_tool_common PUBLIC vxp_formats nlohmann_json::nlohmann_json PRIVATE vxp_warnings)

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

# The `vxp` command: a light front end and three modules it loads on demand (cli/modules/module_loader.h), so that a
# command starts without the libraries it does not use. Measured here: OpenImageIO's 260 shared libraries cost
# 300-650 ms to load, OpenVDB's about 100 ms, the rest together a few ms (docs/GPU.md, "Start-up").
#   vxp              inspect, render, bench, the module loader; the format, the GL runtime, OBJ/PLY/STL/OFF import
#                    (OpenMesh); PNG/EXR writing and texture reading forward to vxp-image.so, glTF to vxp-gltf.so
#   vxp-pipeline.so  voxelize, build-svo, extract-lod-points, bake-lookup, simplify-proxy, convert, batch (OpenVDB,
#                    and every importer)
#   vxp-image.so     frame_output.cpp and texture.cpp with OpenImageIO
#   vxp-gltf.so      import_gltf.cpp with tinygltf and Draco
# The modules sit beside vxp in the build tree and in ${CMAKE_INSTALL_LIBDIR}/vxp once installed.
# Sanitizer builds link every command into vxp, as before the split, and build no module: each module holds its own
# copy of the static libraries the front end links too (formats, CLI11, json), whose globals AddressSanitizer's
# ODR check would see twice, and the bundle that needs the split is a Release build. Behaviour is the same.
option(VXP_LINKED_MODULES "Link every command into vxp instead of loading modules (on in sanitizer builds)" OFF)
if(VXP_SANITIZE OR VXP_FUZZ OR VXP_TSAN)
  set(VXP_LINKED_MODULES ON CACHE BOOL "Link every command into vxp instead of loading modules" FORCE)
endif()
if(VXP_LINKED_MODULES)
  add_executable(vxp
    cli/main.cpp cli/global_options.cpp cli/command_inspect.cpp cli/command_render.cpp cli/command_bench.cpp
    cli/view_options.cpp cli/pipeline_commands.cpp cli/command_voxelize.cpp cli/command_convert.cpp
    cli/command_batch.cpp cli/batch_cli.cpp cli/command_package_stages.cpp cli/stage_options.cpp)
  target_link_libraries(vxp PRIVATE vxp_batch vxp_inspect vxp_package_stages vxp_voxelize vxp_runtime vxp_render_tools
                        vxp_bench vxp_mesh_import vxp_tool_common CLI11::CLI11 vxp_warnings)
  target_compile_definitions(vxp PRIVATE VXP_LINKED_MODULES VXP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  install(TARGETS vxp)
else()
file(RELATIVE_PATH VXP_MODULE_INSTALL_SUBDIR "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_LIBDIR}/vxp")
add_library(vxp_module_loader STATIC cli/modules/module_loader.cpp)
target_include_directories(vxp_module_loader PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vxp_module_loader PUBLIC vxp_formats PRIVATE ${CMAKE_DL_LIBS} vxp_warnings)
target_compile_definitions(vxp_module_loader PRIVATE VXP_MODULE_INSTALL_SUBDIR="${VXP_MODULE_INSTALL_SUBDIR}")

# The forwarders of the image functions: objects, not an archive, so that they are in the program before the linker
# looks into tools/render and tools/mesh_import (and never takes frame_output.o or texture.o from there).
add_library(vxp_image_forwarding OBJECT cli/modules/image_forwarding.cpp)
target_link_libraries(vxp_image_forwarding PRIVATE vxp_module_loader vxp_runtime vxp_warnings)
add_library(vxp_gltf_forwarding OBJECT cli/modules/gltf_forwarding.cpp)
target_link_libraries(vxp_gltf_forwarding PRIVATE vxp_module_loader vxp_formats vxp_warnings)

# Options of every module: keep the static libraries' symbols inside the module (the front end has its own copies
# of the format code, say), bind the module's calls to its own code, and record only the libraries it uses.
set(VXP_MODULE_LINK_OPTIONS -Wl,--exclude-libs,ALL -Wl,-Bsymbolic -Wl,--as-needed)

add_library(vxp_image_module MODULE cli/modules/image_module.cpp)
target_link_libraries(vxp_image_module PRIVATE vxp_render_tools vxp_mesh_import vxp_module_loader vxp_warnings)
target_link_options(vxp_image_module PRIVATE ${VXP_MODULE_LINK_OPTIONS})
set_target_properties(vxp_image_module PROPERTIES PREFIX "" OUTPUT_NAME vxp-image)

add_library(vxp_gltf_module MODULE cli/modules/gltf_module.cpp $<TARGET_OBJECTS:vxp_image_forwarding>)
target_link_libraries(vxp_gltf_module PRIVATE vxp_mesh_import vxp_module_loader vxp_warnings)
target_link_options(vxp_gltf_module PRIVATE ${VXP_MODULE_LINK_OPTIONS})
set_target_properties(vxp_gltf_module PROPERTIES PREFIX "" OUTPUT_NAME vxp-gltf)

add_library(vxp_pipeline_module MODULE
  cli/modules/pipeline_module.cpp
  cli/pipeline_commands.cpp
  cli/global_options.cpp
  cli/command_voxelize.cpp
  cli/command_convert.cpp
  cli/command_batch.cpp
  cli/batch_cli.cpp
  cli/command_package_stages.cpp
  cli/stage_options.cpp
  $<TARGET_OBJECTS:vxp_image_forwarding>)
target_link_libraries(vxp_pipeline_module PRIVATE vxp_batch vxp_inspect vxp_package_stages vxp_voxelize
                      vxp_mesh_import vxp_module_loader vxp_tool_common CLI11::CLI11 vxp_warnings)
target_link_options(vxp_pipeline_module PRIVATE ${VXP_MODULE_LINK_OPTIONS})
set_target_properties(vxp_pipeline_module PROPERTIES PREFIX "" OUTPUT_NAME vxp-pipeline)

add_executable(vxp
  cli/main.cpp
  cli/global_options.cpp
  cli/command_inspect.cpp
  cli/command_render.cpp
  cli/command_bench.cpp
  cli/view_options.cpp
  $<TARGET_OBJECTS:vxp_image_forwarding>
  $<TARGET_OBJECTS:vxp_gltf_forwarding>)
target_link_libraries(vxp PRIVATE vxp_inspect vxp_runtime vxp_render_tools vxp_bench vxp_mesh_import vxp_module_loader
                      vxp_tool_common CLI11::CLI11 vxp_warnings)
# Only the libraries the front end's own code calls: OpenImageIO, OpenVDB, tinygltf and Draco come in through the
# modules.
target_link_options(vxp PRIVATE -Wl,--as-needed)
# vxp bench --plot runs scripts/plot-bench from the source tree.
target_compile_definitions(vxp PRIVATE VXP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Building vxp builds what it loads (the tests run build/tools/vxp).
add_dependencies(vxp vxp_pipeline_module vxp_image_module vxp_gltf_module)
install(TARGETS vxp)
install(TARGETS vxp_pipeline_module vxp_image_module vxp_gltf_module LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/vxp)

endif()

set_source_files_properties(inspect/inspect.cpp PROPERTIES COMPILE_OPTIONS "${VXP_OPENMESH_COLOR_FLAGS}")
