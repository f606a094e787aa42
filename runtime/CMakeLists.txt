# runtime/: Eigen only, never GiNaC, by role in the order its folders may depend on each other
# (docs/architecture.md; tests/architecture/check_runtime_layers.sh): base (errors, files,
# processes), numerics, law (the ABI, the sampled loop, loading), control (the controllers and
# baselines), simulation, plants (MuJoCo), reports, sweeps. include/hofa/<name>.h are the
# installed names of include/hofa/<role>/<name>.h.
# The path design (numerics/path_design.h) on its own, Eigen only: derive/model solves a mission's
# paths with it without linking the runtime.
add_library(hofa_path_design STATIC src/numerics/path_design.cc)
target_include_directories(hofa_path_design PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(hofa_path_design PUBLIC Eigen3::Eigen)
hofa_strict(hofa_path_design)
set_target_properties(hofa_path_design PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME path_design)

add_library(hofa_runtime STATIC
  src/control/actuator_allocation.cc
  src/control/controllers.cc
  src/control/linear_baseline.cc
  src/numerics/pole_placement.cc
  src/base/output_file.cc
  src/base/process.cc
  src/numerics/integrators.cc
  src/numerics/loop_margins.cc
  src/law/law.cc
  src/law/reference_path.cc
  src/reports/report.cc
  src/law/linear_closed_loop.cc
  src/simulation/metrics.cc
  src/simulation/run_options.cc
  src/simulation/simulation.cc
  src/sweeps/sweep.cc
  src/sweeps/sweep_report.cc
  src/sweeps/tune_report.cc
)
add_library(hofa::runtime ALIAS hofa_runtime)
target_include_directories(hofa_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
find_package(Threads REQUIRED)  # a sweep's trials run on threads
target_link_libraries(hofa_runtime PUBLIC hofa_path_design Eigen3::Eigen Threads::Threads ${CMAKE_DL_LIBS})
hofa_strict(hofa_runtime)
set_target_properties(hofa_runtime PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME runtime)

# The MuJoCo plant (mujoco_plant.h), with Debian's libmujoco-dev: a part the project needs, so a
# machine without it fails here rather than building a suite without its MuJoCo tests; with
# -DHOFA_WITH_MUJOCO=OFF, a library whose plant says what is missing.
if(HOFA_WITH_MUJOCO)
  find_package(mujoco 2.2 CONFIG)
  if(NOT mujoco_FOUND)
    message(FATAL_ERROR "hofa: the MuJoCo plant needs libmujoco-dev (scripts/setup.sh installs it), "
                        "or configure with -DHOFA_WITH_MUJOCO=OFF")
  endif()
endif()
if(HOFA_WITH_MUJOCO)
  add_library(hofa_mujoco STATIC src/plants/mujoco_plant.cc src/plants/mujoco_load.cc src/plants/mjcf_bundle.cc)
  target_link_libraries(hofa_mujoco PUBLIC hofa_runtime PRIVATE mujoco::mujoco)
else()
  message(STATUS "hofa: without MuJoCo (-DHOFA_WITH_MUJOCO=OFF): --plant mujoco will say so")
  add_library(hofa_mujoco STATIC src/plants/mujoco_absent.cc)
  target_link_libraries(hofa_mujoco PUBLIC hofa_runtime)
endif()
hofa_strict(hofa_mujoco)
set_target_properties(hofa_mujoco PROPERTIES POSITION_INDEPENDENT_CODE ON)
set(HOFA_HAVE_MUJOCO ${HOFA_WITH_MUJOCO} PARENT_SCOPE)
