# hofa_add_controller(<target> SPEC <file> [OUTPUT_DIR <dir>] [TARGET cpp|c] [PRECISION double|float]
#                     [NAME <name>])
#
# Runs `hofa derive` at build time (again whenever the spec or the hofa executable
# changes). TARGET cpp (the default) defines the INTERFACE library <target>: its include path
# holds <model>/<model>.h, it links Eigen. TARGET c defines the static C library <target> built
# from <model>/<model>.c (C99, PRECISION double or float; the project must enable C), whose
# include path holds <model>/<model>.h, linking libm. NAME names the files and functions in
# place of the spec's model (a float and a double build side by side). Works in the hofa tree
# and from the installed package.
function(hofa_add_controller target)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "SPEC;OUTPUT_DIR;TARGET;PRECISION;NAME" "")
  if(NOT ARG_TARGET)
    set(ARG_TARGET cpp)
  endif()
  if(NOT ARG_PRECISION)
    set(ARG_PRECISION double)
  endif()
  if(NOT ARG_TARGET MATCHES "^(cpp|c)$" OR NOT ARG_PRECISION MATCHES "^(double|float)$")
    message(FATAL_ERROR "hofa_add_controller(${target}): TARGET is cpp or c, PRECISION double or float")
  endif()
  if(ARG_PRECISION STREQUAL "float" AND NOT ARG_TARGET STREQUAL "c")
    message(FATAL_ERROR "hofa_add_controller(${target}): PRECISION float needs TARGET c")
  endif()
  if(ARG_TARGET STREQUAL "c" AND NOT CMAKE_C_COMPILER_LOADED)
    message(FATAL_ERROR "hofa_add_controller(${target}): TARGET c needs the C language: project(... LANGUAGES C CXX)")
  endif()
  if(NOT ARG_SPEC)
    message(FATAL_ERROR "hofa_add_controller(${target}): SPEC <file> is required")
  endif()
  get_filename_component(spec "${ARG_SPEC}" ABSOLUTE)
  if(NOT EXISTS "${spec}")
    message(FATAL_ERROR "hofa_add_controller(${target}): no spec ${spec}")
  endif()
  if(NOT ARG_OUTPUT_DIR)
    set(ARG_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/${target}_generated")
  endif()
  get_filename_component(output "${ARG_OUTPUT_DIR}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_BINARY_DIR}")
  # The model's name names the generated files; it is the spec's top-level `name:`, plain or
  # quoted as YAML allows.
  file(STRINGS "${spec}" name_line REGEX "^name:[ \t]*[\"']?[A-Za-z_][A-Za-z0-9_]*")
  if(NOT name_line)
    message(FATAL_ERROR "hofa_add_controller(${target}): ${spec} has no top-level `name:`")
  endif()
  string(REGEX REPLACE "^name:[ \t]*[\"']?([A-Za-z_][A-Za-z0-9_]*).*" "\\1" model "${name_line}")
  set(options)
  if(ARG_NAME)
    set(model "${ARG_NAME}")
    set(options --name "${ARG_NAME}")
  endif()
  set(header "${output}/${model}/${model}.h")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${spec}")
  if(ARG_TARGET STREQUAL "c")
    set(source "${output}/${model}/${model}.c")
    add_custom_command(
      OUTPUT "${header}" "${source}"
      COMMAND hofa::hofa derive "${spec}" --target c --precision ${ARG_PRECISION} ${options} -o "${output}"
      DEPENDS "${spec}" hofa::hofa
      COMMENT "hofa: deriving ${model} (C, ${ARG_PRECISION}) from ${ARG_SPEC}"
      VERBATIM)
    add_library(${target} STATIC "${source}" "${header}")
    set_target_properties(${target} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
    target_include_directories(${target} PUBLIC "${output}")
    target_link_libraries(${target} PUBLIC $<$<NOT:$<C_COMPILER_ID:MSVC>>:m>)
    return()
  endif()
  add_custom_command(
    OUTPUT "${header}" "${output}/${model}/${model}.md"
    COMMAND hofa::hofa derive "${spec}" ${options} -o "${output}"
    DEPENDS "${spec}" hofa::hofa
    COMMENT "hofa: deriving ${model} from ${ARG_SPEC}"
    VERBATIM)
  add_custom_target(${target}_derive DEPENDS "${header}")
  add_library(${target} INTERFACE)
  add_dependencies(${target} ${target}_derive)
  target_sources(${target} INTERFACE "${header}")
  target_include_directories(${target} INTERFACE "${output}")
  target_link_libraries(${target} INTERFACE Eigen3::Eigen)
endfunction()
