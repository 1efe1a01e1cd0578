# vxp_runtime: loads packages and renders them with OpenGL 4.5 (headless through EGL).
add_library(vxp_runtime STATIC
  src/camera.cpp
  src/frame_materials.cpp
  src/frame_plan.cpp
  src/frame_targets.cpp
  src/gl_context.cpp
  src/gl_check.cpp
  src/gpu_lookup_table.cpp
  src/gpu_point_cloud.cpp
  src/gpu_svo.cpp
  src/instance_table.cpp
  src/level_streamer.cpp
  src/mesh_object.cpp
  src/pass_timer.cpp
  src/passes/billboards.cpp
  src/passes/deferred_shading.cpp
  src/passes/mesh_pass.cpp
  src/passes/normal_smoothing.cpp
  src/passes/pass_support.cpp
  src/passes/proxy_prepass.cpp
  src/passes/ssbvb_filter.cpp
  src/passes/svo_raytrace.cpp
  src/program_cache.cpp
  src/renderer.cpp
  src/shader_program.cpp
  src/sparse_commit_plan.cpp
  src/voxel_instance.cpp
  src/voxel_object.cpp)
add_library(vxp::runtime ALIAS vxp_runtime)
set_target_properties(vxp_runtime PROPERTIES EXPORT_NAME runtime)
target_include_directories(vxp_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# runtime/src/gpu_contracts.h includes shaders/gpu_contracts.glsl, the contract both languages read.
target_include_directories(vxp_runtime PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/shaders)
target_link_libraries(vxp_runtime PUBLIC vxp_formats glm::glm PkgConfig::EPOXY PkgConfig::EGL
                                  PRIVATE $<BUILD_INTERFACE:vxp_warnings>)
file(GLOB VXP_SHADER_FILES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/shaders/*.glsl"
     "${PROJECT_SOURCE_DIR}/shaders/*.comp" "${PROJECT_SOURCE_DIR}/shaders/*.vert"
     "${PROJECT_SOURCE_DIR}/shaders/*.geom" "${PROJECT_SOURCE_DIR}/shaders/*.frag")
vxp_embed_shaders(TARGET vxp_runtime FILES ${VXP_SHADER_FILES})
install(TARGETS vxp_runtime EXPORT vxpTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
