# A separate project using the installed (or built) C++ core.
cmake_minimum_required(VERSION 3.18)
project(morphdrone_consumer LANGUAGES CXX)
find_package(morphdrone REQUIRED)
add_executable(consumer main.cpp)
# morphdrone::arch_flags: the instruction-set flags the core was built with (-march=native, or
# none for a portable build); code that includes morphdrone's headers must be compiled alike.
target_link_libraries(consumer PRIVATE morphdrone::morphdrone_core morphdrone::arch_flags)
