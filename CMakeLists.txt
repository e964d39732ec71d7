# SPDX-License-Identifier: GPL-3.0-or-later
# geardyn: nonlinear dynamics of helical gear pairs (library + CLI)
cmake_minimum_required(VERSION 3.25)
project(geardyn VERSION 0.1.0 LANGUAGES C DESCRIPTION "Nonlinear dynamics of helical gear pairs")

include(GNUInstallDirs)
include(CTest)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_C_VISIBILITY_PRESET hidden)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "build type" FORCE)
endif()

option(GD_WERROR "treat warnings as errors" OFF)
set(GD_SANITIZE "" CACHE STRING "sanitizers, e.g. address,undefined")
set(GD_WITH_MPI AUTO CACHE STRING "build the MPI sweep driver: AUTO, ON or OFF")
option(GD_WITH_OPENMP "parallel sweeps with OpenMP" ON)
option(GD_BUILD_CLI "build the geardyn program" ON)
option(GD_BUILD_BENCH "build the benchmarks" ON)
option(BUILD_SHARED_LIBS "build libgeardyn as a shared library" OFF)
option(GD_FUZZ "build libFuzzer targets (needs clang)" OFF)
# the Python package (python/geardyn) and the shared library it loads; the fuzz build's
# coverage-instrumented objects are for the fuzzers only
if(GD_FUZZ)
  set(GD_BUILD_PYTHON_DEFAULT OFF)
else()
  set(GD_BUILD_PYTHON_DEFAULT ON)
endif()
option(GD_BUILD_PYTHON "build the Python package and libgeardyn.so" ${GD_BUILD_PYTHON_DEFAULT})
set(GD_FUZZ_SECONDS 60 CACHE STRING "seconds each fuzz target runs as a test")

include(cmake/GdWarnings.cmake)
include(cmake/GdSanitizers.cmake)

# every dependency is a Debian package found through pkg-config or CMake's own modules
find_package(PkgConfig REQUIRED)
pkg_check_modules(FYAML REQUIRED IMPORTED_TARGET libfyaml)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(LAPACKE REQUIRED IMPORTED_TARGET lapacke)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
find_package(GSL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)
set(THREADS_PREFER_PTHREAD_FLAG ON)
find_package(Threads REQUIRED)
find_package(LAPACK REQUIRED)
if(GD_WITH_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS C)
endif()
if(GD_WITH_MPI STREQUAL "AUTO")
  find_package(MPI COMPONENTS C)
elseif(GD_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
endif()

configure_file(include/geardyn/gd_version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/geardyn/gd_version.h @ONLY)

# where `cmake --install` puts the Python package (Debian's python3 reads
# PREFIX/lib/python3/dist-packages for PREFIX /usr) and the shared library it loads
set(GD_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "install directory of the Python package geardyn, relative to the prefix")
set(GD_PYTHON_LIBRARY_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/geardyn CACHE STRING
    "install directory of libgeardyn.so for the Python package, relative to the prefix")

add_subdirectory(src)
if(GD_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(GD_BUILD_CLI)
  add_subdirectory(cli)
endif()
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(GD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(GD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# install: headers, library, pkg-config file, CMake package, man page
install(DIRECTORY include/geardyn DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/geardyn/gd_version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/geardyn)
# pkg-config: relocatable prefix; a static libgeardyn also needs OpenMP and MPI when built in
file(RELATIVE_PATH GD_PC_RELATIVE_PREFIX /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
string(REGEX REPLACE "/$" "" GD_PC_RELATIVE_PREFIX "${GD_PC_RELATIVE_PREFIX}")
set(GD_PC_LIBS_OPENMP "")
if(GD_WITH_OPENMP)
  set(GD_PC_LIBS_OPENMP "${OpenMP_C_FLAGS}")
endif()
set(GD_PC_REQUIRES_MPI "")
if(MPI_C_FOUND)
  set(GD_PC_REQUIRES_MPI " ompi-c")
endif()
configure_file(cmake/geardyn.pc.in ${CMAKE_CURRENT_BINARY_DIR}/geardyn.pc @ONLY)
# the core library (GSL, LAPACKE, libm) has its own
configure_file(cmake/geardyn-core.pc.in ${CMAKE_CURRENT_BINARY_DIR}/geardyn-core.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/geardyn.pc ${CMAKE_CURRENT_BINARY_DIR}/geardyn-core.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(FILES doc/geardyn.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 OPTIONAL)
include(CMakePackageConfigHelpers)
# the package finds a static library's dependencies (cmake/geardynConfig.cmake.in)
if(BUILD_SHARED_LIBS)
  set(GD_STATIC_LIBS OFF)
else()
  set(GD_STATIC_LIBS ON)
endif()
if(MPI_C_FOUND)
  set(GD_PC_WITH_MPI ON)
else()
  set(GD_PC_WITH_MPI OFF)
endif()
configure_package_config_file(cmake/geardynConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/geardynConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/geardyn)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/geardynConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/geardynConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/geardynConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/geardyn)
install(EXPORT geardynTargets NAMESPACE geardyn:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/geardyn)
