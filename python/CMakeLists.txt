# python/: the `hofa` package (pybind11), built into <build>/python/hofa so that
# PYTHONPATH=<build>/python imports it, and installed into /usr/bin/python3's site directory.
# Built against Debian's /usr/bin/python3 and its numpy, whatever `python3` is on the PATH.
set(Python_EXECUTABLE /usr/bin/python3)
find_package(Python 3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(FATAL_ERROR "hofa: the Python package needs /usr/bin/python3 with its headers and pybind11-dev "
                      "(scripts/setup.sh installs them), or configure with -DHOFA_BUILD_PYTHON=OFF")
endif()

# The libraries the module links are archives; in a shared module they must be position-independent.
foreach(stage symbolic spec model method codegen report pipeline runtime mujoco commands)
  set_target_properties(hofa_${stage} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()

pybind11_add_module(hofa_python MODULE NO_EXTRAS bindings.cc keywords.cc law_functions.cc runs.cc)  # no LTO: a quicker build
set_target_properties(hofa_python PROPERTIES OUTPUT_NAME _hofa LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/hofa)
target_link_libraries(hofa_python PRIVATE hofa_commands)
target_compile_definitions(hofa_python PRIVATE HOFA_HAVE_MUJOCO=$<BOOL:${HOFA_HAVE_MUJOCO}>)
target_compile_options(hofa_python PRIVATE -Wall -Wextra -Wpedantic -Werror)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/python/hofa/__init__.py
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/hofa/__init__.py ${CMAKE_BINARY_DIR}/python/hofa/__init__.py
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hofa/__init__.py)
add_custom_target(hofa_python_files ALL DEPENDS ${CMAKE_BINARY_DIR}/python/hofa/__init__.py)
add_dependencies(hofa_python hofa_python_files)
set(HOFA_PYTHON_DIR ${CMAKE_BINARY_DIR}/python PARENT_SCOPE)

# `cmake --install build --component python`: into the site directory of /usr/bin/python3
# (on Debian /usr/local/lib/python3.X/dist-packages).
execute_process(COMMAND ${Python_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib'))"
                OUTPUT_VARIABLE hofa_python_site OUTPUT_STRIP_TRAILING_WHITESPACE)
install(TARGETS hofa_python LIBRARY DESTINATION ${hofa_python_site}/hofa COMPONENT python EXCLUDE_FROM_ALL)
install(FILES hofa/__init__.py DESTINATION ${hofa_python_site}/hofa COMPONENT python EXCLUDE_FROM_ALL)
