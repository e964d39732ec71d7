# SPDX-License-Identifier: GPL-3.0-or-later
# cmake -DCORE=... -DFULL=... -DOUT=DIR -P compare_set_values.cmake: the two builds of
# case_set_values.c print the same text
foreach(v CORE FULL)
  execute_process(COMMAND ${${v}} OUTPUT_FILE ${OUT}/set_values_${v}.txt RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${${v}} failed: ${rc}")
  endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/set_values_CORE.txt
                        ${OUT}/set_values_FULL.txt RESULT_VARIABLE differ)
if(differ)
  message(FATAL_ERROR "gd_case_set differs between the core and the full library: "
                      "diff ${OUT}/set_values_CORE.txt ${OUT}/set_values_FULL.txt")
endif()
file(READ ${OUT}/set_values_CORE.txt text)
string(REGEX MATCHALL "\tGD_[A-Z]+\t" statuses "${text}")
list(LENGTH statuses n)
if(n LESS 5000)
  message(FATAL_ERROR "only ${n} plain assignments compared")
endif()
message(STATUS "${n} plain assignments give the same case and message in both libraries")
