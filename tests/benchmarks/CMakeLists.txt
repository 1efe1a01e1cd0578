# Google Benchmark targets (not registered with ctest: they measure, they do not pass or fail).
add_executable(voxelize_benchmark voxelize_benchmark.cpp)
target_link_libraries(voxelize_benchmark PRIVATE vxp_voxelize benchmark::benchmark vxp_warnings)
target_compile_definitions(voxelize_benchmark PRIVATE VXP_SHARED_MODELS="${PROJECT_SOURCE_DIR}/../shared/models")
# OpenVDB's meshToVolume against vxp's voxelize stage, one method per run (tests/benchmarks/compare-convert).
add_executable(mesh_to_volume mesh_to_volume.cpp)
target_link_libraries(mesh_to_volume PRIVATE vxp_voxelize nlohmann_json::nlohmann_json vxp_warnings)
