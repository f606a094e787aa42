# tests/: GoogleTest, grouped by what they check.
include(GoogleTest)

# The generated seed controller against the hand-written laws: Eigen only, no GiNaC.
add_executable(test_seed_generated test_seed_generated.cc)
target_include_directories(test_seed_generated PRIVATE ${PROJECT_SOURCE_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_seed_generated PRIVATE Eigen3::Eigen GTest::gtest_main)
hofa_strict(test_seed_generated)
gtest_discover_tests(test_seed_generated)

# The observer and the rejecting law of the models that have one: bits, poles, convergence,
# cancellation in closed loop. Eigen only.
add_executable(test_observer test_observer.cc)
target_include_directories(test_observer PRIVATE ${PROJECT_SOURCE_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_observer PRIVATE Eigen3::Eigen GTest::gtest_main)
hofa_strict(test_observer)
gtest_discover_tests(test_observer)

# The stages of derive/ depend one way: each folder includes only itself and the ones before it;
# the runtime's roles likewise (base, numerics, law, control, simulation, plants, reports, sweeps).
add_test(NAME Architecture.StagesDependOneWay
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_layers.sh ${PROJECT_SOURCE_DIR}/derive)
add_test(NAME Architecture.RuntimeRolesDependOneWay
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_runtime_layers.sh ${PROJECT_SOURCE_DIR}/runtime)

# The derivation, symbolically.
add_executable(test_derivation test_derivation.cc)
target_link_libraries(test_derivation PRIVATE hofa_pipeline GTest::gtest_main)
target_compile_definitions(test_derivation PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hofa_strict(test_derivation)
gtest_discover_tests(test_derivation)

add_executable(test_overrides test_overrides.cc)
target_link_libraries(test_overrides PRIVATE GTest::gtest_main)
target_compile_definitions(test_overrides PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>")
add_dependencies(test_overrides hofa)
hofa_strict(test_overrides)
gtest_discover_tests(test_overrides)

add_executable(test_partition_search test_partition_search.cc)
target_link_libraries(test_partition_search PRIVATE hofa_commands GTest::gtest_main)
target_compile_definitions(test_partition_search PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hofa_strict(test_partition_search)
gtest_discover_tests(test_partition_search)

add_executable(test_shapes test_shapes.cc)
target_link_libraries(test_shapes PRIVATE hofa_pipeline GTest::gtest_main)
target_compile_definitions(test_shapes PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>")
hofa_strict(test_shapes)
gtest_discover_tests(test_shapes)

# The command line.
add_executable(test_cli test_cli.cc)
target_link_libraries(test_cli PRIVATE GTest::gtest_main)
target_compile_definitions(test_cli PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>"
  HOFA_VERSION="${PROJECT_VERSION}")
add_dependencies(test_cli hofa)
hofa_strict(test_cli)
gtest_discover_tests(test_cli)

# Every committed generated header compiles alone with the strictest warnings, both as the
# plain Eigen API and with the plain-C entry that `hofa sim` builds.
file(GLOB_RECURSE generated_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/generated/*.h)
list(FILTER generated_headers EXCLUDE REGEX "/generated/c(_float)?/")  # the C target's: below
get_target_property(eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
foreach(header ${generated_headers})
  get_filename_component(model ${header} NAME_WE)
  add_test(NAME GeneratedCompiles.${model}
    COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -Wall -Wextra -Wpedantic -Werror -fsyntax-only
            -isystem ${eigen_include} -include ${header} -x c++ /dev/null)
  add_test(NAME GeneratedCompiles.${model}.c_entry
    COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -Wall -Wextra -Wpedantic -Werror -fsyntax-only -DHOFA_DEFINE_C_ENTRY
            -isystem ${eigen_include} -include ${PROJECT_SOURCE_DIR}/runtime/include/hofa/law/law_abi.h
            -include ${header} -x c++ /dev/null)
endforeach()

# Each committed generated law's table compiled once (laws/generated_laws.h.in).
set(laws_dir ${CMAKE_CURRENT_BINARY_DIR}/generated_laws)
file(GLOB generated_entries LIST_DIRECTORIES true CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/generated/*)
set(law_sources)
set(LAW_DECLARATIONS "")
foreach(entry ${generated_entries})
  get_filename_component(MODEL ${entry} NAME)
  if(IS_DIRECTORY ${entry} AND EXISTS ${entry}/${MODEL}.h)  # not c/ and c_float/, the C target's
    configure_file(laws/generated_law.cc.in ${laws_dir}/${MODEL}.cc @ONLY)
    list(APPEND law_sources ${laws_dir}/${MODEL}.cc)
    string(APPEND LAW_DECLARATIONS "const hofa_law_v1& ${MODEL}();\n")
  endif()
endforeach()
configure_file(laws/generated_laws.h.in ${laws_dir}/generated_laws.h @ONLY)
add_library(hofa_generated_laws STATIC ${law_sources})
target_include_directories(hofa_generated_laws PUBLIC ${laws_dir} PRIVATE ${PROJECT_SOURCE_DIR}/generated)
target_link_libraries(hofa_generated_laws PUBLIC hofa_runtime)
hofa_strict(hofa_generated_laws)

# The runtime around the compiled-in generated laws: integrators, linear loop, closed loops.
add_executable(test_runtime test_runtime.cc)
target_include_directories(test_runtime PRIVATE ${PROJECT_SOURCE_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_runtime PRIVATE hofa_generated_laws hofa_runtime GTest::gtest_main)
hofa_strict(test_runtime)
gtest_discover_tests(test_runtime)

# The allocation of an input within its limits, u_z2 first, against a brute-force search.
add_executable(test_allocation test_allocation.cc allocation_in_float.cc)
target_link_libraries(test_allocation PRIVATE hofa_generated_laws hofa_runtime GTest::gtest_main)
hofa_strict(test_allocation)
gtest_discover_tests(test_allocation)

# Trials side by side: the sine, the lanes' noise, a sweep's groups against each trial alone.
add_executable(test_lanes test_lanes.cc)
target_include_directories(test_lanes PRIVATE ${PROJECT_SOURCE_DIR}/generated)
target_link_libraries(test_lanes PRIVATE hofa_generated_laws hofa_runtime GTest::gtest_main)
hofa_strict(test_lanes)
gtest_discover_tests(test_lanes)

# hofa sim: compile, cache, load, simulate, report.
add_executable(test_sim test_sim.cc)
target_link_libraries(test_sim PRIVATE hofa_runtime GTest::gtest_main)
target_compile_definitions(test_sim PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>"
  HOFA_VERSION="${PROJECT_VERSION}" HOFA_EIGEN_INCLUDE="${eigen_include}")
add_dependencies(test_sim hofa)
hofa_strict(test_sim)
gtest_discover_tests(test_sim)

# hofa sweep: threads, shards and merge, the summary.
add_executable(test_sweep test_sweep.cc)
target_link_libraries(test_sweep PRIVATE hofa_runtime GTest::gtest_main)
target_compile_definitions(test_sweep PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>")
add_dependencies(test_sweep hofa)
hofa_strict(test_sweep)
gtest_discover_tests(test_sweep)

# Faults a spec or a command line can cause: positioned errors, the budget, safe outputs and cache.
add_executable(test_faults test_faults.cc)
target_link_libraries(test_faults PRIVATE GTest::gtest_main)
target_compile_definitions(test_faults PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>"
  HOFA_EIGEN_INCLUDE="${eigen_include}" HOFA_VERSION="${PROJECT_VERSION}")
add_dependencies(test_faults hofa)
hofa_strict(test_faults)
gtest_discover_tests(test_faults)

# What hofa writes and what it never replaces: derive's output directory, distinct outputs,
# private temporaries, a law cache keyed by the compiler and the processor.
add_executable(test_outputs test_outputs.cc)
target_link_libraries(test_outputs PRIVATE hofa_commands GTest::gtest_main)
target_compile_definitions(test_outputs PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>")
add_dependencies(test_outputs hofa)
hofa_strict(test_outputs)
gtest_discover_tests(test_outputs)

# The other models: hand-written laws and closed-loop conformance.
add_executable(test_models test_models.cc)
target_include_directories(test_models PRIVATE ${PROJECT_SOURCE_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_models PRIVATE hofa_generated_laws hofa_runtime GTest::gtest_main)
hofa_strict(test_models)
gtest_discover_tests(test_models)

# The baselines: the linear baseline's poles on every model and its other paths, the PID's gains
# read from the plant.
add_executable(test_baselines test_baselines.cc)
target_include_directories(test_baselines PRIVATE ${PROJECT_SOURCE_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_baselines PRIVATE hofa_generated_laws hofa_runtime GTest::gtest_main)
hofa_strict(test_baselines)
gtest_discover_tests(test_baselines)

# Every shipped model in closed loop: continuous conformance, fused vs sample by sample, O(h).
add_executable(test_integral_action test_integral_action.cc)
target_include_directories(test_integral_action PRIVATE ${PROJECT_SOURCE_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_integral_action PRIVATE hofa_generated_laws hofa_runtime GTest::gtest_main)
hofa_strict(test_integral_action)
gtest_discover_tests(test_integral_action)

add_executable(test_closed_loops test_closed_loops.cc)
target_include_directories(test_closed_loops PRIVATE ${PROJECT_SOURCE_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_closed_loops PRIVATE hofa_generated_laws hofa_runtime GTest::gtest_main)
hofa_strict(test_closed_loops)
gtest_discover_tests(test_closed_loops)

# The figures of the README and docs/ reproduced (the seed experiment, quoted figures, benchmark names), and the
# benchmarks run once in a short smoke mode (no timing asserted: speed is the benchmarks' job).
if(TARGET hofa_bench)
  add_executable(test_readme test_readme.cc)
  target_compile_definitions(test_readme PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>"
    HOFA_BENCH="$<TARGET_FILE:hofa_bench>")
  target_link_libraries(test_readme PRIVATE GTest::gtest_main)
  add_dependencies(test_readme hofa hofa_bench)
  hofa_strict(test_readme)
  gtest_discover_tests(test_readme PROPERTIES TIMEOUT 300)
  add_test(NAME Bench.Smoke COMMAND hofa_bench --benchmark_min_time=0.0001)
endif()

# docs/paper_figures.md's table and quoted figures: what `hofa sim` gives for the specs
# scripts/paper_figures.sh flies (the script's gnuplot and Python are not run).
add_executable(test_paper_figures test_paper_figures.cc)
target_compile_definitions(test_paper_figures PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>")
target_link_libraries(test_paper_figures PRIVATE GTest::gtest_main)
add_dependencies(test_paper_figures hofa)
hofa_strict(test_paper_figures)
gtest_discover_tests(test_paper_figures PROPERTIES TIMEOUT 300)

# The documents' command blocks run as shown: docs/tutorial.md's commands (to a C controller compiled
# and flown) and the README's tour of the seed.
add_executable(test_tutorial test_tutorial.cc)
target_compile_definitions(test_tutorial PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>")
target_link_libraries(test_tutorial PRIVATE GTest::gtest_main)
add_dependencies(test_tutorial hofa)
hofa_strict(test_tutorial)
gtest_discover_tests(test_tutorial PROPERTIES TIMEOUT 300)

# Use from another project: install, find_package(hofa), hofa_add_controller(), hofa::runtime.
# (Not under sanitizers: the consumer is built without them and cannot link a sanitized runtime.)
if(NOT HOFA_SANITIZE)
  add_test(NAME Consumer.InstalledPackageBuildsAndRederives
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(Consumer.InstalledPackageBuildsAndRederives PROPERTIES TIMEOUT 300)
endif()

# SECURITY.md end to end, as root and as an unprivileged user it creates (root-only parts are
# skipped when not root): planted, linked, damaged and shared caches, concurrent runs, CXX
# without a shell, gnuplot labels, full disks, special output files, a killed `hofa derive`.
# (Not under sanitizers, like the consumer: its timings are sized for the plain build.)
if(NOT HOFA_SANITIZE)
  add_test(NAME Security.Suite
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/security/run.sh $<TARGET_FILE:hofa> ${PROJECT_SOURCE_DIR})
  set_tests_properties(Security.Suite PROPERTIES TIMEOUT 300)
endif()

# The C target (hofa derive --target c): every shipped model's law in C99, double and float,
# derived and built at build time with the strictest C warnings (into c_target/hofa_c*/, a
# prefix generated/ lacks, so that the tests include what was built). The double law against
# the C++ header function by function (law_vs_cpp.cc.in, configured per model); the seed's and
# the 6-DOF's float law against the double law and in closed loop, the rotor model's float
# control step against the double one (test_c_float.cc); the index macros, limits and control
# step against the runtime's sampled loop (test_c_header.cc); every C source with gcc and clang
# and for a Cortex-M4F (toolchains.cmake: .text sizes, calls into double precision).
set(c_warnings -Wall -Wextra -Wpedantic -Werror -Wdouble-promotion)
set(c_dir ${CMAKE_CURRENT_BINARY_DIR}/c_target)
file(GLOB model_specs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/models/*.yaml)
set(c_target_sources)
set(c_target_laws)
set(c_target_files)
foreach(spec ${model_specs})
  get_filename_component(model ${spec} NAME_WE)
  hofa_add_controller(c_${model} SPEC ${spec} TARGET c OUTPUT_DIR ${c_dir}/hofa_c)
  hofa_add_controller(c_${model}_float SPEC ${spec} TARGET c PRECISION float NAME ${model}_float
    OUTPUT_DIR ${c_dir}/hofa_c_float)
  target_compile_options(c_${model} PRIVATE ${c_warnings})
  target_compile_options(c_${model}_float PRIVATE ${c_warnings})
  string(TOUPPER ${model} MACRO)
  set(MODEL ${model})
  set(C_HEADER ${c_dir}/hofa_c/${model}/${model}.h)  # read by EveryIndexMacroNamesItsEntry
  configure_file(c_target/law_vs_cpp.cc.in ${c_dir}/${model}_vs_cpp.cc @ONLY)
  list(APPEND c_target_sources ${c_dir}/${model}_vs_cpp.cc)
  # The same law with its hofa_law_v1_entry (as hofa sim builds it), renamed per model so that
  # all link into one test: it stands in for c_${model} there.
  file(WRITE ${c_dir}/${model}_entry.c "#include <hofa/law_abi.h>\n#define HOFA_DEFINE_C_ENTRY\n"
       "#define hofa_law_v1_entry ${model}_law_v1_entry\n#include <hofa_c/${model}/${model}.c>\n")
  add_library(c_${model}_entry STATIC ${c_dir}/${model}_entry.c)
  set_target_properties(c_${model}_entry PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_include_directories(c_${model}_entry PUBLIC ${c_dir} ${PROJECT_SOURCE_DIR}/runtime/include)
  target_compile_options(c_${model}_entry PRIVATE ${c_warnings})
  target_link_libraries(c_${model}_entry PUBLIC m)
  add_dependencies(c_${model}_entry c_${model})  # its .c derived first
  list(APPEND c_target_laws c_${model}_entry)
  list(APPEND c_target_files ${c_dir}/hofa_c/${model}/${model}.c ${c_dir}/hofa_c_float/${model}_float/${model}_float.c)
endforeach()
add_executable(test_c_target ${c_target_sources} test_c_float.cc test_c_header.cc)
target_include_directories(test_c_target PRIVATE ${PROJECT_SOURCE_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR} ${c_dir}
  ${PROJECT_SOURCE_DIR}/runtime/include)  # hofa/law_abi.h: the signatures the C functions must have
target_link_libraries(test_c_target PRIVATE hofa_generated_laws ${c_target_laws} c_planar_quadrotor_float c_quadrotor_6dof_float
  c_planar_quadrotor_rotors_float
  hofa_runtime GTest::gtest_main)  # the runtime: the control step against its sampled loop (test_c_header.cc)
hofa_strict(test_c_target)
gtest_discover_tests(test_c_target)
string(REPLACE ";" "|" c_target_file_list "${c_target_files}")  # one argument
find_program(arm_gcc arm-none-eabi-gcc)
find_program(clang_c clang)
add_test(NAME CTarget.CompilesWithGccClangAndForCortexM4F
  COMMAND ${CMAKE_COMMAND} -DGCC=${CMAKE_C_COMPILER} -DCLANG=${clang_c} -DARM_GCC=${arm_gcc}
          -DFILES=${c_target_file_list} -DWORK=${c_dir}/objects -DDOCUMENTED=${PROJECT_SOURCE_DIR}/docs/c_target.md
          -P ${CMAKE_CURRENT_SOURCE_DIR}/c_target/toolchains.cmake)

# hofa_add_controller() in-tree: derive at build time, build against it.
hofa_add_controller(seed_law_at_build_time SPEC ${PROJECT_SOURCE_DIR}/models/planar_quadrotor.yaml)
add_executable(test_add_controller test_add_controller.cc)
target_include_directories(test_add_controller PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_add_controller PRIVATE seed_law_at_build_time GTest::gtest_main)
hofa_strict(test_add_controller)
gtest_discover_tests(test_add_controller)

# Random mutations of the seed spec: results or clear errors, nothing else.
add_executable(test_mutations test_mutations.cc)
target_link_libraries(test_mutations PRIVATE hofa_pipeline GTest::gtest_main)
target_compile_definitions(test_mutations PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hofa_strict(test_mutations)
gtest_discover_tests(test_mutations PROPERTIES TIMEOUT 300)

add_executable(test_conditions test_conditions.cc)
target_include_directories(test_conditions PRIVATE ${PROJECT_SOURCE_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_conditions PRIVATE hofa_generated_laws hofa_runtime GTest::gtest_main)
hofa_strict(test_conditions)
gtest_discover_tests(test_conditions)

# The Python package (python/): its pytest suite, a test per file, against the build's package
# and Debian's /usr/bin/python3 with its numpy, scipy and dask.distributed.
if(HOFA_PYTHON_DIR)
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/python)  # where each file's --basetemp goes
  foreach(file ${python_tests})
    get_filename_component(name ${file} NAME_WE)
    add_test(NAME Python.${name} COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
             --basetemp=${CMAKE_CURRENT_BINARY_DIR}/python/${name} ${file}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(Python.${name} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${HOFA_PYTHON_DIR};HOFA_BINARY=$<TARGET_FILE:hofa>;HOFA_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1;HOFA_WITH_MUJOCO=$<BOOL:${HOFA_HAVE_MUJOCO}>")
  endforeach()
endif()

# hofa check and hofa sim with --plant mujoco: the shipped MJCF models, where MuJoCo is built in.
if(HOFA_HAVE_MUJOCO)
  add_executable(test_mujoco test_mujoco.cc)
  target_link_libraries(test_mujoco PRIVATE GTest::gtest_main)
  target_compile_definitions(test_mujoco PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>")
  add_dependencies(test_mujoco hofa)
  hofa_strict(test_mujoco)
  gtest_discover_tests(test_mujoco)
  # Hostile MJCF bundles: refused by hofa's reading of the files, or contained in MuJoCo's child.
  add_executable(test_mjcf_bounds test_mjcf_bounds.cc)
  target_link_libraries(test_mjcf_bounds PRIVATE hofa_mujoco GTest::gtest_main)
  target_compile_definitions(test_mjcf_bounds PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>")
  add_dependencies(test_mjcf_bounds hofa)
  hofa_strict(test_mjcf_bounds)
  gtest_discover_tests(test_mjcf_bounds)
endif()

# Reference paths: the minimum-derivative path through waypoints and the C evaluator.
add_executable(test_path test_path.cc path_lane_by_lane.c)
target_link_libraries(test_path PRIVATE hofa_runtime GTest::gtest_main)
hofa_strict(test_path)
gtest_discover_tests(test_path)

# Missions from the command line: the path flown, hofa plan against a flight, refusals.
add_executable(test_mission test_mission.cc)
target_link_libraries(test_mission PRIVATE GTest::gtest_main)
target_compile_definitions(test_mission PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>")
add_dependencies(test_mission hofa)
hofa_strict(test_mission)
gtest_discover_tests(test_mission)

# The margins of the sampled loop (hofa check --rate): the continuous loop's figures, the linear
# loop's onset simulated, the nonlinear loop's flown by hofa sim --delay, the CLI's output.
add_executable(test_margins test_margins.cc)
target_link_libraries(test_margins PRIVATE hofa_runtime GTest::gtest_main)
target_compile_definitions(test_margins PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>")
add_dependencies(test_margins hofa)
hofa_strict(test_margins)
gtest_discover_tests(test_margins)

# GCC 12 warns of a maybe-uninitialized std::function inside libstdc++'s std::regex when it
# optimizes under the sanitizers (with ASan at -O1 or -O2): a false positive of the library's own code, in
# the tests that read documents' tables or compare printed figures (printed_like) with std::regex;
# everywhere else -Werror holds.
if(HOFA_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  foreach(test_target test_paper_figures test_mission test_margins)
    target_compile_options(${test_target} PRIVATE -Wno-error=maybe-uninitialized)
  endforeach()
endif()

# hofa tune: the search over the loops' bandwidths and shapes on the sweep's trials.
add_executable(test_tune test_tune.cc)
target_link_libraries(test_tune PRIVATE GTest::gtest_main)
target_compile_definitions(test_tune PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>")
add_dependencies(test_tune hofa)
hofa_strict(test_tune)
gtest_discover_tests(test_tune)

# The spec's plant: section: flown in place of the model, by hofa sim and hofa sweep.
add_executable(test_plant test_plant.cc)
target_link_libraries(test_plant PRIVATE GTest::gtest_main)
target_compile_definitions(test_plant PRIVATE HOFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HOFA_BINARY="$<TARGET_FILE:hofa>")
add_dependencies(test_plant hofa)
hofa_strict(test_plant)
gtest_discover_tests(test_plant)
