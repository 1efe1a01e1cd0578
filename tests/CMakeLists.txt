include(GoogleTest)

# Test helpers: a scratch folder per test and a few package builders.
add_library(vxp_test_support STATIC support/test_support.cpp)
target_include_directories(vxp_test_support PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(vxp_test_support PUBLIC vxp_formats GTest::gtest PRIVATE vxp_warnings)

function(vxp_add_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE vxp_test_support ${ARG_LIBS} GTest::gtest_main vxp_warnings)
  gtest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABEL}" DISCOVERY_TIMEOUT 60
                       EXTRA_ARGS --gtest_color=no)
endfunction()

vxp_add_test(formats_tests LABEL formats
  SOURCES formats/codec_test.cpp formats/package_roundtrip_test.cpp formats/package_corruption_test.cpp
          formats/lod_points_test.cpp formats/lookup_pages_test.cpp formats/atomic_write_test.cpp
          formats/hostile_input_test.cpp formats/occupancy_code_test.cpp formats/lod_points_codec_test.cpp
          formats/lod_points_stream_test.cpp formats/surface_offsets_codec_test.cpp formats/spec_example_test.cpp
          formats/materials_test.cpp
  LIBS zstd::libzstd_shared)
target_compile_definitions(formats_tests PRIVATE VXP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vxp_add_test(runtime_tests LABEL runtime
  SOURCES runtime/gl_context_test.cpp runtime/gpu_point_cloud_test.cpp runtime/svo_traversal_test.cpp
          runtime/frame_plan_test.cpp runtime/sparse_commit_plan_test.cpp
  LIBS vxp_runtime vxp_svo)
vxp_add_test(cli_tests LABEL tools
  SOURCES cli/inspect_test.cpp cli/cli_test.cpp cli/heap_settings_test.cpp LIBS vxp_inspect vxp_tool_common)
# The scene file parser, without GL (so it runs with the tools tests, leak checks on under the sanitizers).
vxp_add_test(scene_file_tests LABEL tools SOURCES render/scene_file_test.cpp LIBS vxp_render_tools)

# vxp render through the command line: labelled `render` with the GL suites, which `scripts/test --sanitize` (CI)
# runs and `--sanitize-cpu` leaves out.
vxp_add_test(render_cli_tests LABEL render SOURCES cli/render_cli_test.cpp LIBS vxp_openimageio)
target_compile_definitions(render_cli_tests PRIVATE VXP_BINARY="$<TARGET_FILE:vxp>")
add_dependencies(render_cli_tests vxp)
vxp_add_test(svo_tests LABEL tools
  SOURCES svo/sparse_voxel_octree_test.cpp svo/package_sections_test.cpp svo/package_stages_test.cpp
          svo/octree_stream_test.cpp svo/surface_offsets_test.cpp voxelize/analytic_meshes.cpp
  LIBS vxp_convert vxp_package_stages vxp_inspect)
vxp_add_test(proxy_tests LABEL tools
  SOURCES proxy/enclosing_proxy_test.cpp proxy/enclosure_check_test.cpp proxy/proxy_gap_test.cpp
          proxy/level_proxies_test.cpp proxy/proxy_sections_test.cpp proxy/proxy_test_support.cpp
          voxelize/analytic_meshes.cpp
  LIBS vxp_proxy vxp_package_stages vxp_mesh_import)
target_compile_definitions(proxy_tests PRIVATE VXP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vxp_add_test(render_tests LABEL render
  SOURCES render/render_support.cpp render/reference_accuracy_test.cpp render/mode_agreement_test.cpp
          render/view_robustness_test.cpp render/mixed_scene_test.cpp render/lookup_table_test.cpp
          render/bench_test.cpp render/instanced_scene_test.cpp render/streaming_test.cpp render/billboard_methods_test.cpp
          render/smoothing_test.cpp render/level_surface_test.cpp render/material_shading_test.cpp
          render/alpha_mask_render_test.cpp render/textured_models_test.cpp voxelize/analytic_meshes.cpp
  LIBS vxp_render_tools vxp_bench vxp_package_stages vxp_mesh_import vxp_openimageio)
# Real textured models: the shared folder beside the checkout and Debian's assimp-testmodels (tests skip without).
target_compile_definitions(render_tests PRIVATE VXP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VXP_SHARED_MODELS="${PROJECT_SOURCE_DIR}/../shared/models" VXP_ASSIMP_GLTF2="/usr/share/assimp/models/glTF2")
# Batched instance passes against the per-instance ones, and the box proxy of small instances (issue 7), on the
# render tests' packages.
vxp_add_test(batching_tests LABEL render
  SOURCES runtime/batched_instances_test.cpp runtime/box_proxy_test.cpp render/render_support.cpp
          voxelize/analytic_meshes.cpp
  LIBS vxp_render_tools vxp_package_stages vxp_mesh_import)
target_include_directories(batching_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/render)
target_compile_definitions(batching_tests PRIVATE VXP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(cli_tests PRIVATE VXP_BINARY="$<TARGET_FILE:vxp>")
add_dependencies(cli_tests vxp)
set_source_files_properties(cli/inspect_test.cpp PROPERTIES COMPILE_OPTIONS "${VXP_OPENMESH_COLOR_FLAGS}")

# cmake --install, then an engine-like project that does find_package(vxp) and links vxp::runtime.
add_executable(write_sample_package install/write_sample_package.cpp)
target_link_libraries(write_sample_package PRIVATE vxp_test_support vxp_warnings)
add_test(NAME Install.AnEngineFindsAndLinksTheInstalledRuntime
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-test -DSAMPLE_WRITER=$<TARGET_FILE:write_sample_package>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.cmake)
set_tests_properties(Install.AnEngineFindsAndLinksTheInstalledRuntime PROPERTIES LABELS install TIMEOUT 300)
add_subdirectory(voxelize)
# The parallel stages' tests in one executable for the ThreadSanitizer run (scripts/test --tsan): voxelize
# (tbb::parallel_for, parallel_sort, thread-local scratch), the octree and the package stages, the streamed
# conversion (tbb::parallel_pipeline, pages compressed in parallel, zstd's worker threads, the thread-count
# determinism test), the enclosing proxy. Built alone there, without the vxp binary or the GL runtime, to keep that
# build short.
if(VXP_TSAN)
  vxp_add_test(parallel_stages_tests LABEL tsan
    SOURCES voxelize/analytic_meshes.cpp voxelize/coverage_test.cpp voxelize/exactness_test.cpp
            voxelize/invariance_test.cpp voxelize/normal_test.cpp voxelize/solid_test.cpp
            svo/sparse_voxel_octree_test.cpp svo/package_stages_test.cpp svo/octree_stream_test.cpp
            svo/surface_offsets_test.cpp formats/lod_points_stream_test.cpp proxy/enclosing_proxy_test.cpp
            proxy/enclosure_check_test.cpp proxy/level_proxies_test.cpp proxy/proxy_test_support.cpp
    LIBS vxp_voxelize vxp_convert vxp_package_stages vxp_proxy vxp_inspect vxp_mesh_import TBB::tbb OpenVDB::openvdb)
  target_compile_definitions(parallel_stages_tests PRIVATE VXP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
if(VXP_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
# The batch: vxp convert IN... -o DIR/ -j N (manifest, skips, failures, determinism, a killed batch).
vxp_add_test(batch_tests LABEL tools SOURCES batch/batch_convert_test.cpp batch/interrupt_test.cpp LIBS vxp_proxy)
target_compile_definitions(batch_tests PRIVATE VXP_BINARY="$<TARGET_FILE:vxp>")
add_dependencies(batch_tests vxp)
# Hardening (issue 8): malformed and hostile files, outputs that cannot be written, and the numerical stress suite
# (the renderer's march and the voxelizer against double-precision references written in the tests).
# Both sanitizer runs (scripts/test --sanitize, --sanitize-cpu) include it, with leak checks like every suite.
vxp_add_test(hardening_tests LABEL hardening
  SOURCES hardening/hostile_files_test.cpp hardening/numerical_stress_test.cpp voxelize/analytic_meshes.cpp
  LIBS vxp_render_tools vxp_package_stages vxp_mesh_import vxp_inspect zstd::libzstd_shared)
# The fuzz regression inputs (tests/fuzz/regressions) are read from the source tree.
target_compile_definitions(hardening_tests PRIVATE VXP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The GPU bundle (scripts/gpu-bundle, docs/GPU.md, issue 22): builds with modules only (not the sanitizer builds,
# which link every command into vxp; the bundle is a Release build, and a sanitizer runtime would have to travel).
if(NOT VXP_LINKED_MODULES)
# gl-probe: the GL vendor, renderer, version, extensions and sparse page sizes of a machine, as JSON.
add_executable(gl-probe bundle/gl_probe.cpp)
target_link_libraries(gl-probe PRIVATE vxp_runtime nlohmann_json::nlohmann_json vxp_warnings)
target_link_options(gl-probe PRIVATE -Wl,--as-needed)
# gl-tests: the GL suites (runtime, render, batching) in one binary that links no pipeline: the packages they
# render come from $VXP_TEST_PACKAGES (render_support.cpp), which the bundle script fills by running the suites
# here, and PNG/EXR, textures and glTF would forward to the image and glTF modules, which the bundle does not
# carry. Not a ctest (it needs that folder); the bundle's gpu-check runs it. The analytic meshes' voxel-set helper, the one
# function of theirs that calls OpenVDB, is dropped at link time (sections), so OpenVDB's headers are needed to
# compile it but not its library to link.
# Its sources are the three suites' own, read from their targets, so that it follows them.
set(VXP_GL_TEST_SOURCES)
foreach(suite runtime_tests render_tests batching_tests)
  get_target_property(suite_sources ${suite} SOURCES)
  list(APPEND VXP_GL_TEST_SOURCES ${suite_sources})
endforeach()
list(REMOVE_DUPLICATES VXP_GL_TEST_SOURCES)
add_executable(gl-tests ${VXP_GL_TEST_SOURCES}
  $<TARGET_OBJECTS:vxp_image_forwarding> $<TARGET_OBJECTS:vxp_gltf_forwarding>)
target_include_directories(gl-tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/render)
target_include_directories(gl-tests SYSTEM PRIVATE $<TARGET_PROPERTY:OpenVDB::openvdb,INTERFACE_INCLUDE_DIRECTORIES>
                           $<TARGET_PROPERTY:TBB::tbb,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(gl-tests PRIVATE VXP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VXP_TEST_CARRIED_PACKAGES_ONLY
                           VXP_SHARED_MODELS="${PROJECT_SOURCE_DIR}/../shared/models"
                           VXP_ASSIMP_GLTF2="/usr/share/assimp/models/glTF2"
                           $<TARGET_PROPERTY:OpenVDB::openvdb,INTERFACE_COMPILE_DEFINITIONS>)
target_compile_options(gl-tests PRIVATE -ffunction-sections -fdata-sections)
target_link_libraries(gl-tests PRIVATE vxp_test_support vxp_render_tools vxp_bench vxp_mesh_import vxp_svo vxp_runtime
                      vxp_module_loader GTest::gtest_main vxp_warnings)
target_link_options(gl-tests PRIVATE -Wl,--gc-sections -Wl,--as-needed)
# The bundle's file list against what its programs need, and the front end's structure (no heavy library, no module
# for --version and inspect): tests/bundle/bundle_closure_test.sh. Label `bundle` (scripts/test runs every label).
add_test(NAME Bundle.EveryLibraryTheProgramsNeedIsInTheBundle
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bundle/bundle_closure_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/bundle-test $<TARGET_FILE:write_sample_package>)
set_tests_properties(Bundle.EveryLibraryTheProgramsNeedIsInTheBundle PROPERTIES LABELS bundle TIMEOUT 120)
endif()
