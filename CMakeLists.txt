cmake_minimum_required(VERSION 3.18)
project(morphdrone VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(MORPHDRONE_BUILD_PYTHON "Build the Python extension module" ON)
option(MORPHDRONE_BUILD_TESTS "Build the C++ unit tests (GoogleTest) and examples" OFF)
option(MORPHDRONE_BUILD_BENCHMARKS "Build the C++ benchmarks (Google Benchmark)" OFF)
# -O2 for the generated code: with -march=native the knot's Hessian and Jacobian take 12-20 % less
# than at -O1 and a slalom solve 3-5 % less, for 30 s more build (docs/model.md).
set(MORPHDRONE_GENERATED_OPT "-O2" CACHE STRING "Optimisation flag for the CasADi-generated C code")
# -march=native lets the generated model code and the LDL^T's dense kernels use the build
# machine's vector instructions (FMA, AVX2, AVX-512): 10-16 % less time per Ipopt iteration on the
# slalom (docs/optimiser.md). The binaries then need a processor like the build machine's, so
# turn it off to build a wheel for other machines. Everything that shares Eigen objects with the
# core must be compiled alike, hence for every target here and for the core's users.
option(MORPHDRONE_NATIVE "Compile for the build machine's processor (-march=native)" ON)
set(MORPHDRONE_ARCH_FLAGS "")
if(MORPHDRONE_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native MORPHDRONE_COMPILER_TAKES_MARCH_NATIVE)
  if(MORPHDRONE_COMPILER_TAKES_MARCH_NATIVE)
    set(MORPHDRONE_ARCH_FLAGS -march=native)
    add_compile_options(${MORPHDRONE_ARCH_FLAGS})
  else()
    message(STATUS "morphdrone: the compiler does not take -march=native; generic build")
  endif()
endif()
string(REPLACE ";" " " MORPHDRONE_ARCH_FLAGS_TEXT "${MORPHDRONE_ARCH_FLAGS}")

find_package(Python 3.9 REQUIRED COMPONENTS Interpreter)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(LAPACK REQUIRED)
include(cmake/IpoptPluginHeaders.cmake)

# ---------------------------------------------------------------- generated model (build step)
# joints per wing of the morphing variants, and "fw" the fixed-wing variant (model/fixed_wing.py)
set(MORPHDRONE_VARIANTS n0 n1 n2 n3 fw)
set(MORPHDRONE_MODEL_FUNCTIONS
    model_NN_rnea model_NN_mass_matrix model_NN_bias model_NN_kinematics
    model_NN_frame_jacobians model_NN_aero model_NN_propulsion model_NN_power
    knot_NN knot_NN_jac knot_NN_hess)
set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
# Build steps in Python import morphdrone from the sources and CasADi from wherever the build's
# Python finds it (pip's isolated build environment: through PYTHONPATH, which must be kept).
set(MORPHDRONE_RUN_MODULE ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/run_python_module.py)
set(GEN_SOURCES "")
foreach(n ${MORPHDRONE_VARIANTS})
  foreach(f ${MORPHDRONE_MODEL_FUNCTIONS})
    string(REPLACE "NN" "${n}" name ${f})
    list(APPEND GEN_SOURCES ${GEN_DIR}/md_${name}.c)
  endforeach()
endforeach()
file(GLOB GENERATOR_DEPS CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/python/morphdrone/model/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/python/morphdrone/aero/basis.py
     ${CMAKE_CURRENT_SOURCE_DIR}/python/morphdrone/aero/control_basis.py
     ${CMAKE_CURRENT_SOURCE_DIR}/python/morphdrone/aero/rate_basis.py)
# the named offsets of each variant's parameter vector, for the core's sources (not installed)
set(GEN_LAYOUT_HEADER ${GEN_DIR}/md_parameter_layout.h)
add_custom_command(
  OUTPUT ${GEN_SOURCES} ${GEN_LAYOUT_HEADER}
  COMMAND ${MORPHDRONE_RUN_MODULE} morphdrone.model.generate --out ${GEN_DIR}
  DEPENDS ${GENERATOR_DEPS}
  COMMENT "Generating the model's C code with CasADi"
  VERBATIM)
add_library(morphdrone_generated STATIC ${GEN_SOURCES})
set_source_files_properties(${GEN_SOURCES} PROPERTIES COMPILE_OPTIONS "${MORPHDRONE_GENERATED_OPT};-w")
target_include_directories(morphdrone_generated PUBLIC $<BUILD_INTERFACE:${GEN_DIR}>)

# ---------------------------------------------------------------- C++ core
add_library(morphdrone_core STATIC
  cpp/src/generated.cpp
  cpp/src/model.cpp
  cpp/src/model_file.cpp
  cpp/src/problem.cpp
  cpp/src/solve.cpp
  ${GEN_LAYOUT_HEADER})
if(MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS)
  target_sources(morphdrone_core PRIVATE cpp/src/ldl_solver.cpp cpp/src/supernodal_ldl.cpp)
  # after Ipopt's installed headers, which take precedence where both have a file
  set_source_files_properties(cpp/src/ldl_solver.cpp PROPERTIES
    INCLUDE_DIRECTORIES "${IPOPT_INCLUDE_DIRS};${MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS}"
    COMPILE_OPTIONS "-Wno-unused-parameter")  # Ipopt's headers
else()
  target_sources(morphdrone_core PRIVATE cpp/src/ldl_solver_unavailable.cpp)
endif()
# the solver by job: TNLP adapter, initial guess, Ipopt options, results, validation
target_sources(morphdrone_core PRIVATE
  cpp/src/solver/initial_guess.cpp cpp/src/solver/nlp_adapter.cpp cpp/src/solver/options.cpp
  cpp/src/solver/results.cpp cpp/src/solver/validation.cpp)
target_include_directories(morphdrone_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
add_library(morphdrone::core ALIAS morphdrone_core)
target_include_directories(morphdrone_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(morphdrone_core PUBLIC Eigen3::Eigen PRIVATE morphdrone_generated
                      PkgConfig::IPOPT ${LAPACK_LIBRARIES})
# The core's own flags stay private: -march=native does not go to the installed package's users
# through morphdrone::morphdrone_core (they opt in, morphdroneConfig.cmake.in, docs/install.md).
target_compile_options(morphdrone_core PRIVATE -Wall -Wextra)

# ---------------------------------------------------------------- Python extension
if(MORPHDRONE_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core cpp/src/bindings.cpp)
  target_link_libraries(_core PRIVATE morphdrone_core)
  target_include_directories(_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)  # generated.hpp
  # what `morphdrone doctor` reports: _core.build_info()
  if(MORPHDRONE_ARCH_FLAGS)
    set(MORPHDRONE_BUILD_NATIVE_01 1)
  else()
    set(MORPHDRONE_BUILD_NATIVE_01 0)
  endif()
  string(REPLACE ";" ", " MORPHDRONE_IPOPT_LIBRARIES_TEXT "${IPOPT_LINK_LIBRARIES}")
  string(REPLACE ";" ", " MORPHDRONE_LAPACK_LIBRARIES_TEXT "${LAPACK_LIBRARIES}")
  configure_file(cmake/build_info.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/build_info/morphdrone_build_info.hpp)
  target_include_directories(_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/build_info)
  if(SKBUILD)
    install(TARGETS _core LIBRARY DESTINATION morphdrone)
  endif()
endif()

# ---------------------------------------------------------------- C++ package (not in the wheel)
if(NOT SKBUILD)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  install(TARGETS morphdrone_core morphdrone_generated EXPORT morphdroneTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY cpp/include/morphdrone DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT morphdroneTargets NAMESPACE morphdrone::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/morphdrone)
  export(EXPORT morphdroneTargets NAMESPACE morphdrone::
         FILE ${CMAKE_CURRENT_BINARY_DIR}/morphdroneTargets.cmake)
  configure_package_config_file(cmake/morphdroneConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/morphdroneConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/morphdrone)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/morphdroneConfig.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/morphdrone)
endif()

# ---------------------------------------------------------------- tests, examples, benchmarks
if(MORPHDRONE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
  # the embedding example, flown on a model exported by the Python front end
  add_executable(fly_straight examples/cpp/fly_straight.cpp)
  target_link_libraries(fly_straight PRIVATE morphdrone_core)
  add_custom_command(
    OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/twist.model
    COMMAND ${MORPHDRONE_RUN_MODULE} morphdrone.cli export-model twist
            -o ${CMAKE_CURRENT_BINARY_DIR}/twist.model
    DEPENDS ${GENERATOR_DEPS} ${CMAKE_CURRENT_SOURCE_DIR}/python/morphdrone/model/export.py
            ${CMAKE_CURRENT_SOURCE_DIR}/python/morphdrone/cli.py
    COMMENT "Exporting the twist example design for the C++ example")
  add_custom_target(example_model ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/twist.model)
  add_test(NAME example_fly_straight
           COMMAND fly_straight ${CMAKE_CURRENT_BINARY_DIR}/twist.model)
  # a project of its own finds the package with find_package(morphdrone)
  add_test(NAME example_find_package
           COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test
                   ${CMAKE_CURRENT_SOURCE_DIR}/examples/cpp/consumer
                   ${CMAKE_CURRENT_BINARY_DIR}/consumer
                   --build-generator ${CMAKE_GENERATOR}
                   --build-options -Dmorphdrone_DIR=${CMAKE_CURRENT_BINARY_DIR}
                   --test-command consumer ${CMAKE_CURRENT_BINARY_DIR}/twist.model)
  # the same project against the installed package, whose targets carry no -march=native
  add_test(NAME example_installed_package
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_CURRENT_BINARY_DIR}
                   -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
                   -DMODEL=${CMAKE_CURRENT_BINARY_DIR}/twist.model
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/test_installed_package.cmake)
endif()
if(MORPHDRONE_BUILD_BENCHMARKS OR MORPHDRONE_BUILD_TESTS)
  add_subdirectory(bench/cpp)
endif()
