# The lab report re-run in simulation: one self-contained HTML page (see README.md).
# The experiments are a small library of their own so the test can call them; they are not library code.
add_library(lab_experiments STATIC lab_experiments.cpp)
target_include_directories(lab_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lab_experiments PUBLIC motortune_all PRIVATE motortune_warnings)

add_executable(lab_report lab_report.cpp)
target_link_libraries(lab_report PRIVATE lab_experiments motortune_all motortune_warnings)
target_compile_definitions(lab_report PRIVATE MOTORTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# tests/test_lab_report.cpp: tests/CMakeLists.txt already makes every tests/test_*.cpp a test program
# (linking motortune_all, with MOTORTUNE_SOURCE_DIR and gtest_discover_tests), and a second target of
# the same name would be an error. So: link the experiments into that target when it exists, and
# define it here only when the tests folder did not (e.g. its glob changes).
if(MOTORTUNE_BUILD_TESTS)
  if(TARGET test_lab_report)
    target_link_libraries(test_lab_report PRIVATE lab_experiments)
  else()
    find_package(GTest REQUIRED)
    include(GoogleTest)
    add_executable(test_lab_report ${PROJECT_SOURCE_DIR}/tests/test_lab_report.cpp)
    target_link_libraries(test_lab_report PRIVATE lab_experiments GTest::gtest GTest::gtest_main
                          motortune_warnings)
    target_compile_definitions(test_lab_report PRIVATE MOTORTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    gtest_discover_tests(test_lab_report DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 600)
  endif()
endif()
