# libFuzzer targets (VXP_FUZZ=ON, clang): the package reader and the mesh importers, each input written to a
# temporary file and read through the same calls the CLI makes. scripts/fuzz builds them in build-fuzz/,
# writes the seed corpora (scripts/fuzz-seeds) and runs them.
find_package(GTest CONFIG REQUIRED)  # the seed writer reuses the tests' sample package builder

function(vxp_add_fuzzer name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

# Package reader: open, every section read, inspect and verify (vxp inspect --verify).
vxp_add_fuzzer(fuzz_package fuzz_package.cpp)
target_link_libraries(fuzz_package PRIVATE vxp_inspect vxp_formats)

# OBJ / OFF / STL / PLY through import_mesh (OpenMesh); the first byte picks the extension.
vxp_add_fuzzer(fuzz_mesh_openmesh fuzz_mesh_openmesh.cpp)
target_link_libraries(fuzz_mesh_openmesh PRIVATE vxp_mesh_import)

# glTF / GLB through import_mesh (tinygltf, Draco); an input that is a bare Draco stream is wrapped in a GLB.
vxp_add_fuzzer(fuzz_mesh_gltf fuzz_mesh_gltf.cpp)
target_link_libraries(fuzz_mesh_gltf PRIVATE vxp_mesh_import nlohmann_json::nlohmann_json)

# Draco streams alone, each wrapped in a GLB as above (no time spent on glTF JSON).
vxp_add_fuzzer(fuzz_mesh_draco fuzz_mesh_draco.cpp)
target_link_libraries(fuzz_mesh_draco PRIVATE vxp_mesh_import nlohmann_json::nlohmann_json)

# Writes the package seeds (sample packages of every codec and page size) into a folder.
add_executable(fuzz_seed_packages write_seed_packages.cpp ${PROJECT_SOURCE_DIR}/tests/support/test_support.cpp)
target_include_directories(fuzz_seed_packages PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(fuzz_seed_packages PRIVATE vxp_formats GTest::gtest)

# The scene file parser (tools/render/scene_file.h); seeds in tests/fuzz/seeds/scene.
vxp_add_fuzzer(fuzz_scene_file fuzz_scene_file.cpp)
target_link_libraries(fuzz_scene_file PRIVATE vxp_render_tools)
