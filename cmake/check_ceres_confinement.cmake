# ctest CeresConfinement: only the shooting fit includes Ceres (and glog, which Ceres logs through).
# Allowed: src/identify/shooting_fit.cpp, src/identify/segment_cost.hpp, src/identify/generated/*;
# glog also in src/cli/main.cpp (it raises glog's threshold for the command line).
# Run: cmake -DSOURCE_DIR=<repo> -P cmake/check_ceres_confinement.cmake
if(NOT SOURCE_DIR)
  message(FATAL_ERROR "SOURCE_DIR is not set")
endif()
file(GLOB_RECURSE files RELATIVE ${SOURCE_DIR}
     ${SOURCE_DIR}/src/*.cpp ${SOURCE_DIR}/src/*.hpp ${SOURCE_DIR}/include/*.hpp)
set(violations "")
foreach(file ${files})
  file(STRINGS ${SOURCE_DIR}/${file} lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"](ceres|glog)/")
  if(NOT lines)
    continue()
  endif()
  set(ceres_allowed FALSE)
  if(file STREQUAL "src/identify/shooting_fit.cpp" OR file STREQUAL "src/identify/segment_cost.hpp"
     OR file MATCHES "^src/identify/generated/")
    set(ceres_allowed TRUE)
  endif()
  foreach(line ${lines})
    if(line MATCHES "ceres/" AND NOT ceres_allowed)
      list(APPEND violations "${file}: ${line}")
    elseif(line MATCHES "glog/" AND NOT (file STREQUAL "src/identify/shooting_fit.cpp"
                                         OR file STREQUAL "src/cli/main.cpp"))
      list(APPEND violations "${file}: ${line}")
    endif()
  endforeach()
endforeach()
list(LENGTH files count)
if(violations)
  string(REPLACE ";" "\n  " text "${violations}")
  message(FATAL_ERROR "Ceres or glog included outside the shooting fit (src/identify/shooting_fit.cpp, "
                      "segment_cost.hpp, generated/):\n  ${text}")
endif()
message(STATUS "CeresConfinement: ${count} files checked, Ceres only in the shooting fit")
