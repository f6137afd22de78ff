find_package(GTest REQUIRED)
include(GoogleTest)

# Test code is compiled at -O1 in a Release build: the library it calls keeps -O3, and the test bodies'
# own speed does not matter, while -O3 made them the larger half of CI's compile (test_cli_bad_input
# 18.7 s at -O3 against 11.4 s at -O1, test_csv 8.0 against 5.1; 226 of 560 compile-seconds were tests).
add_library(motortune_test_code INTERFACE)
target_compile_options(motortune_test_code INTERFACE $<$<CONFIG:Release>:-O1>)

# One test program per module: tests/test_<module>.cpp. Data paths are compile definitions so tests
# run from any working directory.
# Programs whose tests carry the label `slow`: fits of whole datasets and end-to-end tunes. They run the
# code of the fast tests on more data; CI's sanitizer tier leaves them out (ctest -LE slow).
# MOTORTUNE_BUILD_SLOW_TESTS=OFF leaves them out of the build (the sanitizer tier, which would not run them).
set(motortune_slow_test_programs test_datasets test_cli_autotune test_identify_golden)
option(MOTORTUNE_BUILD_SLOW_TESTS "Build the test programs labelled slow" ON)

# The layer each test program links: its module's own layer and those below it, so that a test of the
# numerics cannot lean on identification or tuning, nor an I/O test on either (a test that needs more
# fails to link). Programs not listed — the CLI tests, which run the built command line and read its
# files, and the report's — link the whole library.
set(motortune_tests_of_core test_cascade test_design test_feedforward test_format test_identify_integrators
    test_measurement test_metrics test_pid test_plant test_simulation test_whiteness)
set(motortune_tests_of_io test_csv test_gains_sections test_json_files test_log_reader test_long_csv test_model_sections
    test_reference test_sampling test_scale_expr test_signal_spec test_sysid_json)
set(motortune_tests_of_identify test_identify test_identify_golden test_identify_model_choice
    test_identify_sampling test_identify_stages test_identify_validation test_wpilog)
set(motortune_tests_of_tune test_gain_export test_presets test_tune)
function(motortune_test_layer name out)
  if(name IN_LIST motortune_tests_of_core)
    set(${out} motortune_core PARENT_SCOPE)
  elseif(name IN_LIST motortune_tests_of_io)
    set(${out} motortune_io PARENT_SCOPE)
  elseif(name IN_LIST motortune_tests_of_identify)
    set(${out} motortune_identify motortune_io PARENT_SCOPE)
  elseif(name IN_LIST motortune_tests_of_tune)
    set(${out} motortune_tune motortune_io PARENT_SCOPE)
  else()
    set(${out} motortune_all PARENT_SCOPE)
  endif()
endfunction()
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${test_sources})
  get_filename_component(name ${source} NAME_WE)
  if(name IN_LIST motortune_slow_test_programs AND NOT MOTORTUNE_BUILD_SLOW_TESTS)
    continue()
  endif()
  add_executable(${name} ${source})
  motortune_test_layer(${name} layer)
  target_link_libraries(${name} PRIVATE ${layer} GTest::gtest GTest::gtest_main motortune_warnings
                        motortune_test_code)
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
# The field table's flags (tune's flags parsed in process).
target_link_libraries(test_tune_fields PRIVATE motortune_cli_lib)
target_link_libraries(test_identify_fields PRIVATE motortune_cli_lib)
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
