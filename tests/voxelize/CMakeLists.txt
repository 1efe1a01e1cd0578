# The voxelize stage: mesh import, conservative surface voxelization, the .vdb file, the CLI command.
vxp_add_test(voxelize_tests LABEL voxelize
  SOURCES analytic_meshes.cpp coverage_test.cpp exactness_test.cpp invariance_test.cpp normal_test.cpp
          import_test.cpp colour_test.cpp vertex_colour_test.cpp alpha_mask_test.cpp material_majority_test.cpp voxel_normals_test.cpp not_carried_test.cpp gltf_test.cpp
          file_normals_test.cpp vdb_file_test.cpp cli_voxelize_test.cpp solid_test.cpp
  LIBS vxp_voxelize vxp_mesh_import vxp_render_tools vxp_openimageio TBB::tbb OpenVDB::openvdb
       nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF draco::draco)
# draco::draco for the Draco encoder of vertex_colour_test.cpp, after TinyGLTF: Debian's libdraco exports a tinygltf
# of its own (built without file system callbacks), and the first library linked wins the symbols.
# Real meshes from the shared folder beside the checkout (tests skip when it is absent).
target_compile_definitions(voxelize_tests PRIVATE
  VXP_SHARED_MODELS="${PROJECT_SOURCE_DIR}/../shared/models"
  VXP_ASSIMP_GLTF2="/usr/share/assimp/models/glTF2"
  VXP_BINARY="$<TARGET_FILE:vxp>")
add_dependencies(voxelize_tests vxp)
# The mesh reference draws the file's own normals (issue 24): a real EGL context, so labelled with the render suites.
vxp_add_test(reference_normals_tests LABEL render
  SOURCES reference_normals_test.cpp analytic_meshes.cpp
  LIBS vxp_render_tools vxp_voxelize vxp_mesh_import vxp_openimageio OpenVDB::openvdb TBB::tbb
       nlohmann_json::nlohmann_json)
