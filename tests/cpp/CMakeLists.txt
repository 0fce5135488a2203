find_package(GTest REQUIRED)
add_executable(morphdrone_tests test_generated.cpp test_problem.cpp test_fixed_wing.cpp
  test_solver.cpp test_nlp_derivatives.cpp)
# the core's private headers (transcription, generated functions, layout, solver/)
target_include_directories(morphdrone_tests PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
if(MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS)
  target_sources(morphdrone_tests PRIVATE test_ldl_solver.cpp test_supernodal_ldl.cpp)
  set_source_files_properties(test_supernodal_ldl.cpp PROPERTIES INCLUDE_DIRECTORIES
    "${PROJECT_SOURCE_DIR}/cpp/src")
  set_source_files_properties(test_ldl_solver.cpp PROPERTIES INCLUDE_DIRECTORIES
    "${PROJECT_SOURCE_DIR}/cpp/src;${IPOPT_INCLUDE_DIRS};${MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS}"
    COMPILE_OPTIONS "-Wno-unused-parameter")
endif()
set_source_files_properties(test_problem.cpp test_solver.cpp test_nlp_derivatives.cpp PROPERTIES
  INCLUDE_DIRECTORIES
  "${PROJECT_SOURCE_DIR}/cpp/src")
# tests that need a real model use the one exported for the C++ example (top-level CMakeLists)
target_compile_definitions(morphdrone_tests PRIVATE
  MORPHDRONE_TEST_MODEL="${PROJECT_BINARY_DIR}/twist.model")
add_dependencies(morphdrone_tests example_model)
# the generated table of parameter offsets (md_parameter_layout.h)
target_include_directories(morphdrone_tests PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(morphdrone_tests PRIVATE morphdrone_core PkgConfig::IPOPT GTest::gtest GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(morphdrone_tests)
