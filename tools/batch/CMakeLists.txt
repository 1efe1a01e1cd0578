# The batch: many conversions at once, locally (`vxp convert IN... -o DIR/ -j N`) or as a Slurm job array
# (`vxp batch`), over one manifest of work.
add_library(vxp_batch STATIC manifest.cpp batch_task.cpp process.cpp local_batch.cpp slurm.cpp)
target_include_directories(vxp_batch PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vxp_batch
  PUBLIC vxp_convert vxp_tool_common nlohmann_json::nlohmann_json
  PRIVATE vxp_mesh_import vxp_warnings)
