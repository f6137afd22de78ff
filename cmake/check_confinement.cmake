# ctest CeresConfinement and NloptConfinement: each heavy dependency is included by one stage only.
#   ceres  Ceres (and glog, which Ceres logs through) only in the shooting fit: src/identify/shooting_fit.cpp,
#          src/identify/segment_cost.hpp, src/identify/generated/*; glog also in src/cli/main.cpp (it
#          raises glog's threshold for the command line).
#   nlopt  NLopt only in the tuner's search: src/tune/tune.cpp.
# The build enforces the same split (motortune_shooting and motortune_search are the only object
# libraries that compile against Ceres and NLopt); this check catches an include that happens to resolve
# anyway because Debian installs both into /usr/include.
# Run: cmake -DSOURCE_DIR=<repo> -DCHECK=ceres|nlopt -P cmake/check_confinement.cmake
if(NOT SOURCE_DIR OR NOT CHECK)
  message(FATAL_ERROR "SOURCE_DIR and CHECK (ceres or nlopt) must be set")
endif()
# One rule per line: "<include regex>|<allowed file regex>".
if(CHECK STREQUAL "ceres")
  set(rules "ceres/|^src/identify/(shooting_fit[.]cpp|segment_cost[.]hpp|generated/.*)$"
            "glog/|^src/(identify/shooting_fit|cli/main)[.]cpp$")
  set(where "the shooting fit (src/identify/shooting_fit.cpp, segment_cost.hpp, generated/)")
elseif(CHECK STREQUAL "nlopt")
  set(rules "nlopt[.]h|^src/tune/tune[.]cpp$")
  set(where "the tuner's search (src/tune/tune.cpp)")
else()
  message(FATAL_ERROR "CHECK must be ceres or nlopt, not '${CHECK}'")
endif()
file(GLOB_RECURSE files RELATIVE ${SOURCE_DIR}
     ${SOURCE_DIR}/src/*.cpp ${SOURCE_DIR}/src/*.hpp ${SOURCE_DIR}/include/*.hpp)
set(violations "")
foreach(file ${files})
  file(STRINGS ${SOURCE_DIR}/${file} lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
  foreach(line ${lines})
    foreach(rule ${rules})
      string(FIND "${rule}" "|" bar)
      string(SUBSTRING "${rule}" 0 ${bar} include_regex)
      math(EXPR after "${bar} + 1")
      string(SUBSTRING "${rule}" ${after} -1 allowed_regex)
      if(line MATCHES "[<\"]${include_regex}" AND NOT file MATCHES "${allowed_regex}")
        list(APPEND violations "${file}: ${line}")
      endif()
    endforeach()
  endforeach()
endforeach()
list(LENGTH files count)
if(violations)
  string(REPLACE ";" "\n  " text "${violations}")
  message(FATAL_ERROR "${CHECK} included outside ${where}:\n  ${text}")
endif()
message(STATUS "${CHECK} confinement: ${count} files checked, only in ${where}")
