# SPDX-License-Identifier: GPL-3.0-or-later
# one test program per module (unit/test_<module>.c) and shell catalogues for the CLI (cli/test_*.sh)
file(GLOB GD_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.c)
foreach(src ${GD_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${GD_WARNING_FLAGS})
  target_include_directories(${name} PRIVATE ${GD_PRIVATE_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE GD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             GD_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_link_libraries(${name} PRIVATE geardyn m)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS unit TIMEOUT 900)
endforeach()

if(GD_BUILD_CLI)
  file(GLOB GD_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_*.sh)
  foreach(script ${GD_CLI_TESTS})
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME cli_${name}
             COMMAND bash ${script} $<TARGET_FILE:geardyn_cli> ${PROJECT_SOURCE_DIR})
    set_tests_properties(cli_${name} PROPERTIES LABELS cli TIMEOUT 900)
  endforeach()
endif()

# the report's decimation and other pure figure helpers (cli/report/decimate.c), tested
# without PLplot
if(TARGET test_plot_decimate)
  target_sources(test_plot_decimate PRIVATE ${PROJECT_SOURCE_DIR}/cli/report/decimate.c)
  target_include_directories(test_plot_decimate PRIVATE ${PROJECT_SOURCE_DIR}/cli/report)
endif()

# examples/minimal.c, the tour of the public API (doc/api.md), linked against the core only
add_executable(example_minimal ${PROJECT_SOURCE_DIR}/examples/minimal.c)
target_compile_options(example_minimal PRIVATE ${GD_WARNING_FLAGS})
target_link_libraries(example_minimal PRIVATE geardyn_core)
add_test(NAME example_minimal COMMAND example_minimal)
set_tests_properties(example_minimal PROPERTIES LABELS unit TIMEOUT 300
  PASS_REGULAR_EXPRESSION "mesh force = .*load switches.*warning: --set: solver.dt: ")

# examples/embed.c, the run in memory of doc/api.md ("Embedding: a run in memory"), against
# the full library
add_executable(example_embed ${PROJECT_SOURCE_DIR}/examples/embed.c)
target_compile_options(example_embed PRIVATE ${GD_WARNING_FLAGS})
target_link_libraries(example_embed PRIVATE geardyn m)
add_test(NAME example_embed COMMAND example_embed)
set_tests_properties(example_embed PROPERTIES LABELS unit TIMEOUT 300
  PASS_REGULAR_EXPRESSION "max \\|p\\| to 0.1 s: .* 2000 rows after it, the last at t = 0.2000 s.*Poincare samples, status complete")

# "auto" seen by a caller built with -ffast-math, against the core only
add_executable(test_auto_fast_math ${CMAKE_CURRENT_SOURCE_DIR}/api/test_auto_fast_math.c)
target_compile_options(test_auto_fast_math PRIVATE ${GD_WARNING_FLAGS} -ffast-math)
target_include_directories(test_auto_fast_math PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_auto_fast_math PRIVATE geardyn_core m)
add_test(NAME test_auto_fast_math COMMAND test_auto_fast_math)
set_tests_properties(test_auto_fast_math PROPERTIES LABELS unit TIMEOUT 300)

# gd_case_set of the core and of the full library: the same case and message for every value
# the core takes
foreach(lib geardyn_core geardyn)
  add_executable(case_set_values_${lib} ${CMAKE_CURRENT_SOURCE_DIR}/api/case_set_values.c)
  target_compile_options(case_set_values_${lib} PRIVATE ${GD_WARNING_FLAGS})
  target_link_libraries(case_set_values_${lib} PRIVATE ${lib})
endforeach()
target_compile_definitions(case_set_values_geardyn_core PRIVATE GD_TEST_CORE=1)
add_test(NAME test_case_set_core_vs_full
         COMMAND ${CMAKE_COMMAND} -DCORE=$<TARGET_FILE:case_set_values_geardyn_core>
                 -DFULL=$<TARGET_FILE:case_set_values_geardyn>
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/api/compare_set_values.cmake)
set_tests_properties(test_case_set_core_vs_full PROPERTIES LABELS unit TIMEOUT 300)

# the JSON texts' test parses them
if(TARGET test_json)
  target_link_libraries(test_json PRIVATE PkgConfig::CJSON)
endif()

# the gear orbit's test solves its own shooting Newton and eigenproblems (LAPACKE)
if(TARGET test_gear_orbit)
  target_link_libraries(test_gear_orbit PRIVATE PkgConfig::LAPACKE)
endif()

# the report's phase-portrait drawing (cli/report/plot.c, decimate.c) against PLplot's
# memcairo device: the pixels of the report's layer against every segment drawn
if(TARGET test_plot_layer)
  target_sources(test_plot_layer PRIVATE ${PROJECT_SOURCE_DIR}/cli/report/plot.c
                                         ${PROJECT_SOURCE_DIR}/cli/report/decimate.c)
  target_include_directories(test_plot_layer PRIVATE ${PROJECT_SOURCE_DIR}/cli/report)
  target_link_libraries(test_plot_layer PRIVATE PkgConfig::PLPLOT)
endif()

# the Python package's suite (tests/python, pytest) against <build>/python. Debian's python3
# first: python3-numpy and python3-pytest install for it (another python3 on PATH may lack
# them). Only in builds without a sanitizer: there the library is instrumented and the
# interpreter is not, and loading it through ctypes needs the sanitizer's runtime preloaded
# into python3, whose own allocations LeakSanitizer would then report as the library's; the
# library's memory is checked by its C tests under ASan and valgrind. RUN_SERIAL: its test
# of two threads running at once needs both cores.
if(GD_BUILD_PYTHON AND NOT GD_SANITIZE AND GD_BUILD_CLI)
  if(EXISTS /usr/bin/python3)
    set(GD_PYTHON_DEFAULT /usr/bin/python3)
  else()
    find_program(GD_PYTHON_DEFAULT python3)
  endif()
  set(GD_PYTHON ${GD_PYTHON_DEFAULT} CACHE FILEPATH "the python3 that runs tests/python")
  if(GD_PYTHON)
    add_test(NAME python_pytest
             COMMAND ${GD_PYTHON} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/python
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python_pytest PROPERTIES LABELS python TIMEOUT 900 RUN_SERIAL TRUE
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;GEARDYN_PROGRAM=$<TARGET_FILE:geardyn_cli>;GEARDYN_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  else()
    message(WARNING "no python3: the Python package's tests (tests/python) are not registered")
  endif()
endif()
