# SPDX-License-Identifier: GPL-3.0-or-later
# Two libraries from one tree, one .c per concern, the folders deciding where a file goes:
#   geardyn_core  case schema, geometry, mesh stiffness, model, simulation, status: needs GSL,
#                 LAPACKE and libm only (for embedders)
#                 = mesh/ dynamics/ case/ status.c + core/ (what only the core has: its
#                 gd_case_set for plain values)
#   geardyn       everything: the core's objects + io/ (YAML loader, writers, HDF5 and CSV
#                 series) run/ (runs, sweeps) analysis/ (spectra, Lyapunov, regimes) orbit/
#                 (periodic orbits: the gear pair's flow, shooting, continuation)
set(GD_COMMON_DIRS mesh dynamics case)
set(GD_CORE_ONLY_DIRS core)
set(GD_FULL_ONLY_DIRS io run analysis orbit)
macro(gd_glob_dirs var)
  set(${var})
  foreach(dir ${ARGN})
    file(GLOB_RECURSE files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.c)
    list(APPEND ${var} ${files})
  endforeach()
endmacro()
gd_glob_dirs(GD_COMMON_SOURCES ${GD_COMMON_DIRS})
list(APPEND GD_COMMON_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/status.c)
gd_glob_dirs(GD_CORE_ONLY_SOURCES ${GD_CORE_ONLY_DIRS})
gd_glob_dirs(GD_FULL_ONLY_SOURCES ${GD_FULL_ONLY_DIRS})
# a source in no list would be built into neither library: say so at configure time
file(GLOB_RECURSE GD_ALL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
foreach(src ${GD_ALL_SOURCES})
  if(NOT src IN_LIST GD_COMMON_SOURCES AND NOT src IN_LIST GD_CORE_ONLY_SOURCES
     AND NOT src IN_LIST GD_FULL_ONLY_SOURCES)
    message(FATAL_ERROR "${src}: in no library; put it in a folder listed in src/CMakeLists.txt")
  endif()
endforeach()

# the private headers of every layer, for the library and for white-box tests
set(GD_PRIVATE_INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/mesh
    ${CMAKE_CURRENT_SOURCE_DIR}/dynamics ${CMAKE_CURRENT_SOURCE_DIR}/case
    ${CMAKE_CURRENT_SOURCE_DIR}/run ${CMAKE_CURRENT_SOURCE_DIR}/analysis
    ${CMAKE_CURRENT_SOURCE_DIR}/io ${CMAKE_CURRENT_SOURCE_DIR}/orbit)
set(GD_PRIVATE_INCLUDE_DIRS ${GD_PRIVATE_INCLUDE_DIRS} PARENT_SCOPE)

# what every library target and its object library compile with
function(gd_library_settings target)
  target_compile_options(${target} PRIVATE ${GD_WARNING_FLAGS})
  target_compile_definitions(${target} PRIVATE GD_BUILDING_LIBRARY)
  target_include_directories(${target}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
           $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${GD_PRIVATE_INCLUDE_DIRS})
  if(GD_FUZZ)
    # coverage instrumentation of the library itself, so the fuzzers see the parsers' branches
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

# the objects both libraries share, compiled once
add_library(geardyn_common OBJECT ${GD_COMMON_SOURCES})
gd_library_settings(geardyn_common)
# the objects go into the shared library for Python too (CMAKE_POSITION_INDEPENDENT_CODE
# already asks it of every target; the object libraries say it themselves)
set_target_properties(geardyn_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(geardyn_common PRIVATE PkgConfig::LAPACKE GSL::gsl)
if(GD_WITH_OPENMP)
  # compiled as the rest of the full library is (the shared sources hold no OpenMP construct,
  # so neither library gets an OpenMP dependency from them)
  target_link_libraries(geardyn_common PRIVATE OpenMP::OpenMP_C)
  target_compile_definitions(geardyn_common PRIVATE GD_WITH_OPENMP=1)
endif()
if(MPI_C_FOUND)
  target_compile_definitions(geardyn_common PRIVATE GD_WITH_MPI=1)
endif()
set(GD_CORE_LINK PkgConfig::LAPACKE GSL::gsl ${LAPACK_LIBRARIES} m)

add_library(geardyn_core $<TARGET_OBJECTS:geardyn_common> ${GD_CORE_ONLY_SOURCES})
gd_library_settings(geardyn_core)
target_link_libraries(geardyn_core PRIVATE ${GD_CORE_LINK})

# the full library's own objects, compiled once for the library and its shared twin (below)
add_library(geardyn_full OBJECT ${GD_FULL_ONLY_SOURCES})
set_target_properties(geardyn_full PROPERTIES POSITION_INDEPENDENT_CODE ON)
# zlib: the time-series writer deflates its chunks itself (io/series.c); Threads: its thread
set(GD_FULL_LINK PkgConfig::FYAML PkgConfig::CJSON PkgConfig::FFTW hdf5::hdf5 ZLIB::ZLIB
    Threads::Threads ${GD_CORE_LINK})
if(GD_WITH_OPENMP)
  list(APPEND GD_FULL_LINK OpenMP::OpenMP_C)
endif()
if(MPI_C_FOUND)
  list(APPEND GD_FULL_LINK MPI::MPI_C)
endif()
add_library(geardyn $<TARGET_OBJECTS:geardyn_common> $<TARGET_OBJECTS:geardyn_full>)
foreach(target geardyn_full geardyn)
  gd_library_settings(${target})
  target_link_libraries(${target} PRIVATE ${GD_FULL_LINK})
  if(GD_WITH_OPENMP)
    target_compile_definitions(${target} PRIVATE GD_WITH_OPENMP=1)
  endif()
  if(MPI_C_FOUND)
    target_compile_definitions(${target} PRIVATE GD_WITH_MPI=1)
  endif()
endforeach()

foreach(lib geardyn geardyn_core)
  set_target_properties(${lib} PROPERTIES VERSION ${PROJECT_VERSION}
                        SOVERSION ${PROJECT_VERSION_MAJOR})
endforeach()
install(TARGETS geardyn geardyn_core EXPORT geardynTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

# libgeardyn.so for the Python package (ctypes loads a shared library): the same objects as
# libgeardyn, position-independent, so the package computes what the program computes. With
# BUILD_SHARED_LIBS the library itself is that. It installs into a directory of its own under
# the library directory, beside no static library that a -lgeardyn link would miss for it.
set(GD_PYTHON_LIBRARY_TARGET "" PARENT_SCOPE)
if(GD_BUILD_PYTHON)
  if(BUILD_SHARED_LIBS)
    set(GD_PYTHON_LIBRARY_TARGET geardyn PARENT_SCOPE)
  else()
    add_library(geardyn_shared SHARED $<TARGET_OBJECTS:geardyn_common>
                $<TARGET_OBJECTS:geardyn_full>)
    target_link_libraries(geardyn_shared PRIVATE ${GD_FULL_LINK})
    set_target_properties(geardyn_shared PROPERTIES OUTPUT_NAME geardyn
      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
    install(TARGETS geardyn_shared LIBRARY DESTINATION ${GD_PYTHON_LIBRARY_INSTALL_DIR}
            NAMELINK_SKIP)
    set(GD_PYTHON_LIBRARY_TARGET geardyn_shared PARENT_SCOPE)
  endif()
endif()
