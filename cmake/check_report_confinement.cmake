# ctest ReportConfinement: the report (src/report, include/motortune/report) is analysis and rendering over
# the documents; it links neither the identification nor the tuner, so neither Ceres nor NLopt.
#   1. motortune_report's link closure (REPORT_LINKS, comma-separated, collected at configure time by
#      motortune_link_closure in CMakeLists.txt) holds no ceres, nlopt, glog, motortune_identify, motortune_tune
#      or their object libraries (motortune_shooting, motortune_search);
#   2. no file of the report includes identify.hpp, tune.hpp, a ceres/ or glog/ header or nlopt.
# Run: cmake -DSOURCE_DIR=<repo> -DREPORT_LINKS=a,b,c -P cmake/check_report_confinement.cmake
if(NOT SOURCE_DIR)
  message(FATAL_ERROR "SOURCE_DIR is not set")
endif()
if(NOT DEFINED REPORT_LINKS OR REPORT_LINKS STREQUAL "")
  message(FATAL_ERROR "REPORT_LINKS is not set (motortune_report's link closure)")
endif()
string(REPLACE "," ";" links "${REPORT_LINKS}")
set(violations "")
foreach(link ${links})
  string(TOLOWER "${link}" lower)
  if(lower MATCHES "ceres|nlopt|glog|motortune_identify|motortune_tune|motortune_shooting|motortune_search")
    list(APPEND violations "motortune_report links ${link}")
  endif()
endforeach()
file(GLOB_RECURSE files RELATIVE ${SOURCE_DIR}
     ${SOURCE_DIR}/src/report/*.cpp ${SOURCE_DIR}/src/report/*.hpp ${SOURCE_DIR}/include/motortune/report/*.hpp)
foreach(file ${files})
  file(STRINGS ${SOURCE_DIR}/${file} lines REGEX "^[ \t]*#[ \t]*include")
  foreach(line ${lines})
    if(line MATCHES "[<\"/](identify|tune)\\.hpp[>\"]" OR line MATCHES "[<\"](ceres|glog)/" OR line MATCHES "nlopt")
      list(APPEND violations "${file}: ${line}")
    endif()
  endforeach()
endforeach()
list(LENGTH files count)
list(LENGTH links link_count)
if(violations)
  string(REPLACE ";" "\n  " text "${violations}")
  message(FATAL_ERROR "The report reaches the identification or the tuner:\n  ${text}")
endif()
message(STATUS "ReportConfinement: ${count} report files and ${link_count} libraries in its link closure "
               "checked: no identify, tune, Ceres or NLopt")
