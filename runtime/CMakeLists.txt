# runtime/: Eigen only, never GiNaC: the compiled-law interface (law_abi.h), integrators,
# controllers, the linear closed-loop model, simulation, sweeps and metrics.
add_library(hofa_runtime STATIC
  src/controllers.cc
  src/linear_baseline.cc
  src/pole_placement.cc
  src/output_file.cc
  src/process.cc
  src/integrators.cc
  src/law.cc
  src/report.cc
  src/linear_closed_loop.cc
  src/simulation.cc
  src/sweep.cc
  src/sweep_report.cc
)
add_library(hofa::runtime ALIAS hofa_runtime)
target_include_directories(hofa_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
find_package(Threads REQUIRED)  # a sweep's trials run on threads
target_link_libraries(hofa_runtime PUBLIC Eigen3::Eigen Threads::Threads ${CMAKE_DL_LIBS})
hofa_strict(hofa_runtime)
set_target_properties(hofa_runtime PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME runtime)

# The MuJoCo plant (mujoco_plant.h): with Debian's libmujoco-dev where CMake finds it, else a
# library whose plant says what is missing.
find_package(mujoco 2.2 CONFIG QUIET)
if(mujoco_FOUND)
  add_library(hofa_mujoco STATIC src/mujoco_plant.cc src/mujoco_load.cc src/mjcf_bundle.cc)
  target_link_libraries(hofa_mujoco PUBLIC hofa_runtime PRIVATE mujoco::mujoco)
else()
  message(STATUS "hofa: no MuJoCo (libmujoco-dev): --plant mujoco will say so")
  add_library(hofa_mujoco STATIC src/mujoco_absent.cc)
  target_link_libraries(hofa_mujoco PUBLIC hofa_runtime)
endif()
hofa_strict(hofa_mujoco)
set_target_properties(hofa_mujoco PROPERTIES POSITION_INDEPENDENT_CODE ON)
set(HOFA_HAVE_MUJOCO ${mujoco_FOUND} PARENT_SCOPE)
