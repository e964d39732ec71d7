# SPDX-License-Identifier: GPL-3.0-or-later
# libgeardyn: one .c per concern, grouped by layer (mesh, dynamics, run, analysis, io); the list
# is the directories
file(GLOB_RECURSE GD_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
# the private headers of every layer, for the library and for white-box tests
set(GD_PRIVATE_INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/mesh
    ${CMAKE_CURRENT_SOURCE_DIR}/dynamics ${CMAKE_CURRENT_SOURCE_DIR}/run
    ${CMAKE_CURRENT_SOURCE_DIR}/analysis ${CMAKE_CURRENT_SOURCE_DIR}/io)
set(GD_PRIVATE_INCLUDE_DIRS ${GD_PRIVATE_INCLUDE_DIRS} PARENT_SCOPE)
add_library(geardyn ${GD_LIB_SOURCES})
target_compile_options(geardyn PRIVATE ${GD_WARNING_FLAGS})
target_compile_definitions(geardyn PRIVATE GD_BUILDING_LIBRARY)
target_include_directories(geardyn
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
         $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${GD_PRIVATE_INCLUDE_DIRS})
target_link_libraries(geardyn PRIVATE PkgConfig::FYAML PkgConfig::CJSON PkgConfig::FFTW
  PkgConfig::LAPACKE GSL::gsl hdf5::hdf5 ${LAPACK_LIBRARIES} m)
if(GD_WITH_OPENMP)
  target_link_libraries(geardyn PRIVATE OpenMP::OpenMP_C)
  target_compile_definitions(geardyn PRIVATE GD_WITH_OPENMP=1)
endif()
if(MPI_C_FOUND)
  target_link_libraries(geardyn PRIVATE MPI::MPI_C)
  target_compile_definitions(geardyn PRIVATE GD_WITH_MPI=1)
endif()
if(GD_FUZZ)
  # coverage instrumentation of the library itself, so the fuzzers see the parsers' branches
  target_compile_options(geardyn PRIVATE -fsanitize=fuzzer-no-link)
endif()
set_target_properties(geardyn PROPERTIES VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR})
install(TARGETS geardyn EXPORT geardynTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
