# ctest example_installed_package: install the C++ package into the build tree, check that its
# exported targets pass no instruction-set flags to their users, then build the consumer project
# against the installed package (not the build tree) and run it.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DMODEL=... -P test_installed_package.cmake
set(prefix ${BUILD_DIR}/installed-package)
set(consumer ${BUILD_DIR}/consumer-installed)
file(REMOVE_RECURSE ${prefix} ${consumer})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}")
  endif()
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
file(GLOB_RECURSE exported ${prefix}/*/morphdroneTargets*.cmake)
if(NOT exported)
  message(FATAL_ERROR "no morphdroneTargets.cmake under ${prefix}")
endif()
foreach(f ${exported})
  file(STRINGS ${f} flags REGEX "INTERFACE_COMPILE_OPTIONS.*-march")
  if(flags)
    message(FATAL_ERROR "${f} passes instruction-set flags to the package's users: ${flags}")
  endif()
endforeach()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/cpp/consumer -B ${consumer}
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
run(${CMAKE_COMMAND} --build ${consumer})
run(${consumer}/consumer ${MODEL})
run(${consumer}/fly_straight ${MODEL})
