# An independent simulator of hardware-like DC motors that judges motortune's gains from the outside
# (see README.md). It must not link the motortune library: only the standard library, nlohmann_json,
# and the project's warning / C++-standard interface targets (which carry no motortune code).
add_executable(hardware_check hardware_check.cpp hardware_sim.cpp gains_file.cpp)
target_link_libraries(hardware_check PRIVATE nlohmann_json::nlohmann_json)
foreach(interface motortune_cxx motortune_warnings)
  if(TARGET ${interface})
    target_link_libraries(hardware_check PRIVATE ${interface})
  endif()
endforeach()
target_compile_features(hardware_check PRIVATE cxx_std_20)

# Issue #11's acceptance criteria as tests. The first checks the simulator itself (closed-form
# responses, sticking, sensor); the second runs the default autotune on a log of the lab motor with
# hardware effects and checks its gains on hardware-like variants (exit 1 when a check fails).
if(MOTORTUNE_BUILD_TESTS)
  add_test(NAME HardwareCheck.Selftest COMMAND hardware_check selftest)
  set_tests_properties(HardwareCheck.Selftest PROPERTIES TIMEOUT 60 LABELS hardware_check)
  add_test(NAME HardwareCheck.DefaultAutotuneSurvivesHardwareLikeMotors
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh $<TARGET_FILE:motortune_cli>
                   ${CMAKE_CURRENT_BINARY_DIR}/default_autotune $<TARGET_FILE:hardware_check>)
  set_tests_properties(HardwareCheck.DefaultAutotuneSurvivesHardwareLikeMotors PROPERTIES
                       TIMEOUT 300 LABELS "hardware_check;issue11")
endif()
