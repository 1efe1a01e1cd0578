# Embeds GLSL files into a generated C++ source so that binaries run from any folder.
#   vxp_embed_shaders(TARGET <lib> FILES a.comp b.vert ...)
# generates shader_sources.cpp defining vxp::shaders::find(name) over { name, text } pairs.

set(VXP_EMBED_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/EmbedShadersScript.cmake")

function(vxp_embed_shaders)
  cmake_parse_arguments(ARG "" "TARGET" "FILES" ${ARGN})
  set(out "${CMAKE_CURRENT_BINARY_DIR}/shader_sources.cpp")
  add_custom_command(
    OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${out} "-DFILES=${ARG_FILES}" -P "${VXP_EMBED_SCRIPT}"
    DEPENDS ${ARG_FILES} "${VXP_EMBED_SCRIPT}"
    COMMENT "Embedding ${ARG_TARGET} shaders"
    VERBATIM)
  target_sources(${ARG_TARGET} PRIVATE "${out}")
endfunction()
