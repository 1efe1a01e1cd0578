# Run with cmake -P: installs the build into a scratch prefix, builds the consumer project against it,
# and runs it on a package written by vxp itself. Inputs: BUILD_DIR, SOURCE_DIR, WORK_DIR, VXP.
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()
run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix")
foreach(f bin/vxp include/vxp/formats/package_reader.h include/vxp/runtime/gl_context.h include/vxp/version.h
          lib/cmake/vxp/vxpConfig.cmake)
  if(NOT EXISTS "${WORK_DIR}/prefix/${f}")
    message(FATAL_ERROR "cmake --install did not install ${f}")
  endif()
endforeach()
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/tests/install/consumer" -B "${WORK_DIR}/build" -G Ninja
    "-DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix")
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
# The consumer reads a package; write one with the test helper binary's sample (the installed vxp
# cannot make one until the stages land, so the formats tests' sample is used).
run("${SAMPLE_WRITER}" "${WORK_DIR}/sample.vxp")
run("${WORK_DIR}/build/consumer" "${WORK_DIR}/sample.vxp")
if(NOT last_output MATCHES "sections")
  message(FATAL_ERROR "consumer printed: ${last_output}")
endif()
message(STATUS "installed and consumed: ${last_output}")
