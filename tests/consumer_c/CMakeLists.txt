cmake_minimum_required(VERSION 3.20)
project(flight_controller LANGUAGES C)

find_package(hofa 0.1 REQUIRED)

# Derives the law in C99 float from the spec at build time (again whenever the spec changes).
hofa_add_controller(quadrotor_law SPEC planar_quadrotor.yaml TARGET c PRECISION float)

add_executable(controller main.c)
target_link_libraries(controller PRIVATE quadrotor_law)
