# Ipopt's plug-in interface for linear solvers (SparseSymLinearSolverInterface, TSymLinearSolver,
# StdAugSystemSolver, AlgorithmBuilder) is compiled into libipopt but Ipopt 3.11, the version of
# Debian 12, does not install its headers. They are taken from the source archive of exactly the
# installed version (Debian's archive, checksum pinned); newer Ipopt versions that install them
# are used as they are. Sets MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS (empty: no LDL^T solver).
#
#   -DMORPHDRONE_LDL=OFF                 build without the LDL^T solver (MUMPS only)
#   -DMORPHDRONE_IPOPT_SOURCE=FILE.tar.gz  a local copy of the archive (offline builds)
set(MORPHDRONE_LDL AUTO CACHE STRING "LDL^T linear solver for Ipopt: AUTO, ON or OFF")
set(MORPHDRONE_IPOPT_SOURCE "" CACHE FILEPATH "Ipopt source archive matching the installed Ipopt")
set(MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS "")

# archives of the Ipopt versions Debian ships, by their SHA-256
set(_ipopt_sha256_3.11.9 84991b13ce22e4a4aa0756a5db290c2b811bf82ff4e9124d1a71867118e6ab2d)

function(_morphdrone_find_ipopt_plugin_headers)
  find_path(_installed IpSparseSymLinearSolverInterface.hpp PATHS ${IPOPT_INCLUDE_DIRS}
            NO_DEFAULT_PATH)
  if(_installed)
    set(MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS ${_installed} PARENT_SCOPE)
    return()
  endif()
  set(version ${IPOPT_VERSION})
  if(NOT DEFINED _ipopt_sha256_${version})
    message(STATUS "morphdrone: no plug-in headers for Ipopt ${version}; LDL^T solver off")
    return()
  endif()
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/ipopt-plugin-headers)
  set(archive ${MORPHDRONE_IPOPT_SOURCE})
  if(NOT archive)
    set(archive ${dir}/coinor-ipopt_${version}.orig.tar.gz)
    if(NOT EXISTS ${archive})
      set(url http://deb.debian.org/debian/pool/main/c/coinor-ipopt/coinor-ipopt_${version}.orig.tar.gz)
      message(STATUS "morphdrone: fetching Ipopt ${version}'s plug-in headers from ${url}")
      file(DOWNLOAD ${url} ${archive} STATUS status TIMEOUT 120
           EXPECTED_HASH SHA256=${_ipopt_sha256_${version}})
      list(GET status 0 code)
      if(NOT code EQUAL 0)
        file(REMOVE ${archive})
        message(STATUS "morphdrone: download failed (${status}); LDL^T solver off")
        return()
      endif()
    endif()
  endif()
  file(SHA256 ${archive} sum)
  if(NOT sum STREQUAL _ipopt_sha256_${version})
    message(STATUS "morphdrone: ${archive} is not Ipopt ${version}'s source; LDL^T solver off")
    return()
  endif()
  file(ARCHIVE_EXTRACT INPUT ${archive} DESTINATION ${dir}
       PATTERNS "Ipopt-${version}/Ipopt/src/Algorithm/*.hpp"
                "Ipopt-${version}/Ipopt/src/LinAlg/*.hpp"
                "Ipopt-${version}/Ipopt/src/LinAlg/TMatrices/*.hpp")
  set(src ${dir}/Ipopt-${version}/Ipopt/src)
  set(MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS
      ${src}/Algorithm ${src}/Algorithm/LinearSolvers ${src}/LinAlg ${src}/LinAlg/TMatrices
      PARENT_SCOPE)
endfunction()

if(NOT MORPHDRONE_LDL STREQUAL "OFF")
  _morphdrone_find_ipopt_plugin_headers()
  if(MORPHDRONE_LDL STREQUAL "ON" AND NOT MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS)
    message(FATAL_ERROR "MORPHDRONE_LDL=ON but Ipopt's plug-in headers are not available")
  endif()
endif()
