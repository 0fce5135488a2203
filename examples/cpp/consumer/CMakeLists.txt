# A separate project using the installed (or built) C++ core.
cmake_minimum_required(VERSION 3.18)
project(morphdrone_consumer LANGUAGES CXX)
find_package(morphdrone REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE morphdrone::morphdrone_core)
