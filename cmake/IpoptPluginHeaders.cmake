# Ipopt's plug-in interface for linear solvers (SparseSymLinearSolverInterface, TSymLinearSolver,
# StdAugSystemSolver, AlgorithmBuilder) is compiled into libipopt but Ipopt 3.11, the version of
# Debian 12, does not install its headers. They are taken from the source archive of exactly the
# installed version, which scripts/ipopt_source.sh brings with the package client
# (`apt-get source --download-only coinor-ipopt`); the archive's checksum is pinned here. Newer
# Ipopt versions that install the headers are used as they are. Nothing is downloaded here.
# Sets MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS (empty: no LDL^T solver) and
# MORPHDRONE_LDL_STATE (a short sentence for the build info: why the solver is in or out).
#
#   -DMORPHDRONE_LDL=OFF                    build without the LDL^T solver (MUMPS only)
#   -DMORPHDRONE_LDL=ON                     fail unless the LDL^T solver can be built
#   -DMORPHDRONE_IPOPT_SOURCE=FILE.tar.gz   Ipopt's source archive (default: the one
#                                           scripts/ipopt_source.sh leaves in build/ipopt-source/)
set(MORPHDRONE_LDL AUTO CACHE STRING "LDL^T linear solver for Ipopt: AUTO, ON or OFF")
set_property(CACHE MORPHDRONE_LDL PROPERTY STRINGS AUTO ON OFF)
set(MORPHDRONE_IPOPT_SOURCE "" CACHE FILEPATH "Ipopt source archive matching the installed Ipopt")
set(MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS "")
set(MORPHDRONE_LDL_STATE "")

# source archives of the Ipopt versions Debian ships, by their SHA-256
set(_ipopt_sha256_3.11.9 84991b13ce22e4a4aa0756a5db290c2b811bf82ff4e9124d1a71867118e6ab2d)

# Sets `reason` in the caller when the headers cannot be had.
function(_morphdrone_find_ipopt_plugin_headers)
  find_path(_installed IpSparseSymLinearSolverInterface.hpp PATHS ${IPOPT_INCLUDE_DIRS}
            NO_DEFAULT_PATH)
  if(_installed)
    set(MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS ${_installed} PARENT_SCOPE)
    set(MORPHDRONE_LDL_STATE "plug-in headers installed with Ipopt ${IPOPT_VERSION}" PARENT_SCOPE)
    return()
  endif()
  set(version ${IPOPT_VERSION})
  if(NOT DEFINED _ipopt_sha256_${version})
    string(CONCAT r "Ipopt ${version} installs no plug-in headers and its source archive's "
           "checksum is not known to cmake/IpoptPluginHeaders.cmake")
    set(reason "${r}" PARENT_SCOPE)
    return()
  endif()
  set(archive ${MORPHDRONE_IPOPT_SOURCE})
  if(NOT archive)
    set(archive ${PROJECT_SOURCE_DIR}/build/ipopt-source/coinor-ipopt_${version}.orig.tar.gz)
  endif()
  if(NOT EXISTS ${archive})
    string(CONCAT r "Ipopt's source archive ${archive} is missing: run "
           "`bash scripts/ipopt_source.sh` (apt-get source --download-only coinor-ipopt) and "
           "pass -DMORPHDRONE_IPOPT_SOURCE=<archive>")
    set(reason "${r}" PARENT_SCOPE)
    return()
  endif()
  file(SHA256 ${archive} sum)
  if(NOT sum STREQUAL _ipopt_sha256_${version})
    string(CONCAT r "${archive} is not Ipopt ${version}'s source archive (SHA-256 ${sum}, "
           "expected ${_ipopt_sha256_${version}})")
    set(reason "${r}" PARENT_SCOPE)
    return()
  endif()
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/ipopt-plugin-headers)
  file(ARCHIVE_EXTRACT INPUT ${archive} DESTINATION ${dir}
       PATTERNS "Ipopt-${version}/Ipopt/src/Algorithm/*.hpp"
                "Ipopt-${version}/Ipopt/src/LinAlg/*.hpp"
                "Ipopt-${version}/Ipopt/src/LinAlg/TMatrices/*.hpp")
  set(src ${dir}/Ipopt-${version}/Ipopt/src)
  set(MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS
      ${src}/Algorithm ${src}/Algorithm/LinearSolvers ${src}/LinAlg ${src}/LinAlg/TMatrices
      PARENT_SCOPE)
  set(MORPHDRONE_LDL_STATE "plug-in headers from Ipopt ${version}'s source archive" PARENT_SCOPE)
endfunction()

if(MORPHDRONE_LDL STREQUAL "OFF")
  set(reason "MORPHDRONE_LDL=OFF")
else()
  set(reason "")
  _morphdrone_find_ipopt_plugin_headers()
  if(MORPHDRONE_LDL STREQUAL "ON" AND NOT MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS)
    message(FATAL_ERROR "MORPHDRONE_LDL=ON but the LDL^T solver cannot be built: ${reason}")
  endif()
endif()
if(NOT MORPHDRONE_IPOPT_PLUGIN_INCLUDE_DIRS)
  set(MORPHDRONE_LDL_STATE "off: ${reason}")
  # loud on purpose: without it every solve runs on MUMPS, about 3 times slower
  string(CONCAT _msg "morphdrone: building WITHOUT the LDL^T linear solver (${reason}). Every "
         "trajectory optimisation will use MUMPS, about 3 times slower. `morphdrone doctor` "
         "shows what the installed core uses.")
  message(WARNING "${_msg}")
endif()
