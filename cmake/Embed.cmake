# swell_embed(<out-var> <root> <function> <files>): generate a C++ file whose function
# <function>() returns {relative path -> contents} for <files> under <root>, regenerated
# whenever one of them changes.
function(swell_embed out_var root function files)
  set(output ${CMAKE_CURRENT_BINARY_DIR}/${function}.cpp)
  set(deps "")
  foreach(rel IN LISTS files)
    list(APPEND deps ${root}/${rel})
  endforeach()
  # A list cannot cross the command line intact; pass it with "|" between the names.
  string(REPLACE ";" "|" files_joined "${files}")
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${output} -DROOT=${root} -DFUNCTION=${function}
            "-DFILES=${files_joined}" -P ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
    DEPENDS ${deps} ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
    COMMENT "Embedding ${function}"
    VERBATIM)
  set(${out_var} ${output} PARENT_SCOPE)
endfunction()
