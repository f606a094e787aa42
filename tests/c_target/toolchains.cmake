# cmake -DGCC=.. -DCLANG=.. -DARM_GCC=.. -DFILES=a.c|b.c -DWORK=dir -P toolchains.cmake
#
# Compiles each C file of the C target with gcc and clang (-std=c99 -Wall -Wextra -Wpedantic
# -Werror -Wdouble-promotion -O2) and for a Cortex-M4F (arm-none-eabi-gcc -mcpu=cortex-m4
# -mfpu=fpv4-sp-d16 -mfloat-abi=hard -O2); prints each object's .text size there and its calls
# into double precision (soft-float helpers, double libm: call sites by their relocations),
# which a float law (file name ending in _float) must not have.
string(REPLACE "|" ";" files "${FILES}")
foreach(tool GCC CLANG ARM_GCC)
  if(NOT ${tool} OR NOT EXISTS "${${tool}}")
    message(FATAL_ERROR "${tool} not found: scripts/setup.sh installs clang and gcc-arm-none-eabi")
  endif()
endforeach()
get_filename_component(arm_bin "${ARM_GCC}" DIRECTORY)
file(MAKE_DIRECTORY "${WORK}")
set(warnings -std=c99 -Wall -Wextra -Wpedantic -Werror -Wdouble-promotion -O2 -c)
set(cortex_m4f -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -mthumb)
# A call into double precision: the EABI's double helpers and conversions, or a libm function
# without the f suffix.
set(double_call "^(__aeabi_d[a-z0-9]+|__aeabi_[a-z0-9]+2d|__extendsfdf2|__truncdfsf2|sin|cos|tan|asin|acos|atan|atan2|sinh|cosh|tanh|exp|expm1|log|sqrt|pow|fabs|fmin|fmax)$")

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "${what} failed:\n${err}${out}")
  endif()
  set(output "${out}" PARENT_SCOPE)
endfunction()

foreach(file ${files})
  get_filename_component(name "${file}" NAME_WE)
  run("gcc ${name}" "${GCC}" ${warnings} "${file}" -o "${WORK}/${name}.gcc.o")
  run("clang ${name}" "${CLANG}" ${warnings} "${file}" -o "${WORK}/${name}.clang.o")
  set(object "${WORK}/${name}.m4f.o")
  run("arm-none-eabi-gcc ${name}" "${ARM_GCC}" ${warnings} ${cortex_m4f} "${file}" -o "${object}")
  run("arm-none-eabi-size ${name}" "${arm_bin}/arm-none-eabi-size" -A "${object}")
  string(REGEX MATCH "\n\\.text[ ]+([0-9]+)" text "${output}")
  set(text "${CMAKE_MATCH_1}")
  # Each call (or tail call) the object makes, one relocation each.
  run("arm-none-eabi-objdump ${name}" "${arm_bin}/arm-none-eabi-objdump" -r "${object}")
  string(REPLACE "\n" ";" relocations "${output}")
  set(count 0)
  set(doubles)
  foreach(relocation ${relocations})
    if(NOT relocation MATCHES "R_ARM_THM_(CALL|JUMP24)[ ]+([A-Za-z0-9_]+)$")
      continue()
    endif()
    set(callee "${CMAKE_MATCH_2}")
    if(callee MATCHES "${double_call}")
      math(EXPR count "${count} + 1")
      list(APPEND doubles "${callee}")
    endif()
  endforeach()
  list(REMOVE_DUPLICATES doubles)
  list(LENGTH doubles functions)
  message("${name}: gcc, clang ok; Cortex-M4F .text ${text} bytes, ${count} double-precision calls to ${functions} functions ${doubles}")
  if(name MATCHES "_float$" AND count GREATER 0)
    message(FATAL_ERROR "${name}: a float law calls into double precision: ${doubles}")
  endif()
endforeach()
