# Mesh import for the voxelize stage: OpenMesh (OBJ PLY STL OFF), tinygltf + Draco (glTF, GLB), OpenImageIO.

# Debian's OpenImageIO 2.4 package config lists /usr/include/opencv4 (libopencv-dev is not installed) among the
# include directories of OpenImageIO::OpenImageIO, and CMake refuses to generate with a missing one. Link the
# library file itself; OpenImageIO_Util's target is clean.
add_library(vxp_openimageio INTERFACE)
get_target_property(VXP_OIIO_LOCATION OpenImageIO::OpenImageIO IMPORTED_LOCATION_NONE)
target_link_libraries(vxp_openimageio INTERFACE "${VXP_OIIO_LOCATION}" OpenImageIO::OpenImageIO_Util)

add_library(vxp_mesh_import STATIC mesh_import.cpp import_openmesh.cpp ply_check.cpp import_gltf.cpp texture.cpp
  texture_footprint.cpp)
target_include_directories(vxp_mesh_import PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vxp_mesh_import
  PUBLIC vxp_formats
  PRIVATE OpenMeshCore TinyGLTF::TinyGLTF draco::draco vxp_openimageio glm::glm nlohmann_json::nlohmann_json vxp_warnings)
# OpenMesh's imported target does not mark its headers as system headers; keep their warnings out.
target_include_directories(vxp_mesh_import SYSTEM PRIVATE $<TARGET_PROPERTY:OpenMeshCore,INTERFACE_INCLUDE_DIRECTORIES>)
set_source_files_properties(import_openmesh.cpp PROPERTIES COMPILE_OPTIONS "${VXP_OPENMESH_COLOR_FLAGS}")
