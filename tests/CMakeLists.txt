find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per module. Data paths are passed as compile definitions so tests run from any
# working directory.
function(motortune_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main motortune_warnings)
  target_compile_definitions(${name} PRIVATE
    MOTORTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MOTORTUNE_SHARED_DATASETS="${PROJECT_SOURCE_DIR}/../shared/datasets"
    MOTORTUNE_CLI="$<TARGET_FILE:motortune_cli>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

motortune_test(test_plant motortune_core)
motortune_test(test_pid motortune_core)
motortune_test(test_simulation motortune_core)
motortune_test(test_metrics motortune_core)
motortune_test(test_design motortune_core)
motortune_test(test_csv motortune_io)
motortune_test(test_json_files motortune_io)
motortune_test(test_signal_spec motortune_io)
motortune_test(test_cli motortune_io)
add_dependencies(test_cli motortune_cli)
motortune_test(test_identify motortune_identify motortune_io)
motortune_test(test_tune motortune_tune motortune_io)
