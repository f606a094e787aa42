# derive/: the hofa CLI and its library (spec reading, jet space and D, the HOFA methods,
# closed-loop design, CSE and C++ emission). The only part that links GiNaC.
add_library(hofa_derive STATIC
  canonical_order.cc
  code_block.cc
  derivation.cc
  design.cc
  emit_controller.cc
  expression_parser.cc
  model.cc
  pipeline.cc
  spec.cc
  total_derivative.cc
)
target_include_directories(hofa_derive PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hofa_derive
  PUBLIC PkgConfig::GINAC Eigen3::Eigen
  PRIVATE yaml-cpp hofa_warnings)

add_executable(hofa main.cc)
target_link_libraries(hofa PRIVATE hofa_derive CLI11::CLI11 hofa_warnings)
