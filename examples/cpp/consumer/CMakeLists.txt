# A separate project using the installed (or built) C++ core: `consumer` evaluates a model,
# `fly_straight` (../fly_straight.cpp) solves a mission with it.
cmake_minimum_required(VERSION 3.18)
project(morphdrone_consumer LANGUAGES CXX)
find_package(morphdrone REQUIRED)
# morphdrone::arch_flags: the instruction-set flags the core was built with (-march=native, or
# none for a portable build); code that includes morphdrone's headers must be compiled alike.
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE morphdrone::morphdrone_core morphdrone::arch_flags)
add_executable(fly_straight ${CMAKE_CURRENT_SOURCE_DIR}/../fly_straight.cpp)
target_link_libraries(fly_straight PRIVATE morphdrone::morphdrone_core morphdrone::arch_flags)
