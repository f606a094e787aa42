# hofa_add_controller(<target> SPEC <file> [OUTPUT_DIR <dir>])
#
# Runs `hofa derive` at build time (again whenever the spec or the hofa executable
# changes) and defines the INTERFACE library <target>: its include path holds
# <model>/<model>.h, it links Eigen. Works in the hofa tree and from the installed package.
function(hofa_add_controller target)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "SPEC;OUTPUT_DIR" "")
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
  set(header "${output}/${model}/${model}.h")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${spec}")
  add_custom_command(
    OUTPUT "${header}" "${output}/${model}/${model}.md"
    COMMAND hofa::hofa derive "${spec}" -o "${output}"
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
