# Supernodal vs simplicial LDL^T on a KKT matrix dumped by a solve (SolveOptions::ldl_dump_kkt).
if(MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS)
  add_executable(bench_ldl bench_ldl.cpp)
  target_include_directories(bench_ldl PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
  target_link_libraries(bench_ldl PRIVATE morphdrone_core)
endif()
