cmake_minimum_required(VERSION 3.20)
project(quadrotor_flight LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)

find_package(hofa 0.1 REQUIRED)

# Derives planar_quadrotor.h from the spec at build time (again whenever the spec changes).
hofa_add_controller(quadrotor_law SPEC planar_quadrotor.yaml)

add_executable(flight main.cpp)
target_link_libraries(flight PRIVATE quadrotor_law hofa::runtime)
