# bench/: hofa_bench (Google Benchmark) and the SymPy peer comparison.
find_package(benchmark REQUIRED)

# The 6-DOF law emitted without common-subexpression elimination, for comparison.
set(no_cse_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(no_cse_header ${no_cse_dir}/quadrotor_6dof_no_cse/quadrotor_6dof_no_cse.h)
add_custom_command(OUTPUT ${no_cse_header}
  COMMAND hofa derive ${PROJECT_SOURCE_DIR}/models/quadrotor_6dof.yaml --no-cse -o ${no_cse_dir}
  DEPENDS hofa ${PROJECT_SOURCE_DIR}/models/quadrotor_6dof.yaml
  COMMENT "hofa: deriving quadrotor_6dof without CSE" VERBATIM)

# The seed's law from the C target, in double and (named planar_quadrotor_float) in float, built
# under hofa_c*/ (a prefix generated/ lacks: the bench includes what was built).
set(c_dir ${CMAKE_CURRENT_BINARY_DIR}/c_target)
hofa_add_controller(bench_seed_c_double SPEC ${PROJECT_SOURCE_DIR}/models/planar_quadrotor.yaml TARGET c
  OUTPUT_DIR ${c_dir}/hofa_c)
hofa_add_controller(bench_seed_c_float SPEC ${PROJECT_SOURCE_DIR}/models/planar_quadrotor.yaml TARGET c
  PRECISION float NAME planar_quadrotor_float OUTPUT_DIR ${c_dir}/hofa_c_float)

# The 7 N bicopter of docs/figures/bicopter_tight.yaml: its allocation along its mission.
hofa_add_controller(bench_bicopter_tight SPEC ${PROJECT_SOURCE_DIR}/docs/figures/bicopter_tight.yaml
  OUTPUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/tight)

add_executable(hofa_bench hofa_bench.cc ${no_cse_header})
target_include_directories(hofa_bench PRIVATE ${PROJECT_SOURCE_DIR}/generated ${PROJECT_SOURCE_DIR}/tests ${no_cse_dir}
  ${c_dir})
target_link_libraries(hofa_bench PRIVATE hofa_commands hofa_pipeline hofa_runtime benchmark::benchmark bench_seed_c_double
  bench_seed_c_float bench_bicopter_tight)
target_compile_definitions(hofa_bench PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The fused loops' lanes are SIMD registers only where the compiler may use this machine's
# (the sweep's plugin is compiled the same way); no contraction, so that the numbers stay those
# of the other builds.
target_compile_options(hofa_bench PRIVATE -march=native -ffp-contract=off -fno-math-errno)
# (Eigen aligned as in the runtime library, whose objects the bench shares.)
target_compile_definitions(hofa_bench PRIVATE EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MALLOC_ALREADY_ALIGNED=1)
hofa_strict(hofa_bench)
