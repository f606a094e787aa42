# bench/: hofa_bench (Google Benchmark) and the SymPy peer comparison.
find_package(benchmark REQUIRED)

# The 6-DOF law emitted without common-subexpression elimination, for comparison.
set(no_cse_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(no_cse_header ${no_cse_dir}/quadrotor_6dof_no_cse/quadrotor_6dof_no_cse.h)
add_custom_command(OUTPUT ${no_cse_header}
  COMMAND hofa derive ${PROJECT_SOURCE_DIR}/models/quadrotor_6dof.yaml --no-cse -o ${no_cse_dir}
  DEPENDS hofa ${PROJECT_SOURCE_DIR}/models/quadrotor_6dof.yaml
  COMMENT "hofa: deriving quadrotor_6dof without CSE" VERBATIM)

add_executable(hofa_bench hofa_bench.cc ${no_cse_header})
target_include_directories(hofa_bench PRIVATE ${PROJECT_SOURCE_DIR}/generated ${PROJECT_SOURCE_DIR}/tests ${no_cse_dir})
target_link_libraries(hofa_bench PRIVATE hofa_pipeline hofa_runtime benchmark::benchmark)
target_compile_definitions(hofa_bench PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hofa_strict(hofa_bench)
