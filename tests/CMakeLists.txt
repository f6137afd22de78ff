find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per module: tests/test_<module>.cpp. Data paths are compile definitions so tests
# run from any working directory.
# Programs whose tests carry the label `slow`: fits of whole datasets and end-to-end tunes. They run the
# code of the fast tests on more data; CI's sanitizer tier leaves them out (ctest -LE slow).
# MOTORTUNE_BUILD_SLOW_TESTS=OFF leaves them out of the build (the sanitizer tier, which would not run them).
set(motortune_slow_test_programs test_datasets test_cli_autotune test_identify_golden)
option(MOTORTUNE_BUILD_SLOW_TESTS "Build the test programs labelled slow" ON)
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${test_sources})
  get_filename_component(name ${source} NAME_WE)
  if(name IN_LIST motortune_slow_test_programs AND NOT MOTORTUNE_BUILD_SLOW_TESTS)
    continue()
  endif()
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE motortune_all GTest::gtest GTest::gtest_main motortune_warnings)
  target_compile_definitions(${name} PRIVATE
    MOTORTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MOTORTUNE_SHARED_DATASETS="${PROJECT_SOURCE_DIR}/../shared/datasets"
    MOTORTUNE_CLI="$<TARGET_FILE:motortune_cli>")
  set(properties TIMEOUT 600)
  if(name IN_LIST motortune_slow_test_programs)
    list(APPEND properties LABELS slow)
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endforeach()

# The screenshot test decodes Chromium's PNG with zlib.
find_package(ZLIB REQUIRED)
# In-process runs of run_cli (the streams it is given): the command-line layer without main().
target_link_libraries(test_cli_streams PRIVATE motortune_cli_lib)
if(TARGET test_cli_autotune)
  target_link_libraries(test_cli_autotune PRIVATE ZLIB::ZLIB)
endif()

# The installed package, used from outside the tree (tests/consumer). Not in sanitizer or fuzzing builds
# (the hardening build is both): the consumer is a plain build and could not link sanitized static
# libraries.
if(NOT MOTORTUNE_SANITIZE AND NOT MOTORTUNE_BUILD_FUZZERS)
  add_test(NAME InstallConsumer COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
  set_tests_properties(InstallConsumer PROPERTIES TIMEOUT 600)
endif()

# The fuzz targets' corpora and regression inputs, replayed (tests/fuzz; with MOTORTUNE_BUILD_FUZZERS the
# top level builds the fuzzers there instead).
if(NOT MOTORTUNE_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
