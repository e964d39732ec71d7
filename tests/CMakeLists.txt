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
