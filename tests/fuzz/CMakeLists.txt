# libFuzzer targets (MOTORTUNE_BUILD_FUZZERS, clang) or, in a normal test build, replay tests that run
# the same entry functions over the seed corpus and the regression inputs (any compiler).
#
#   fuzz_csv          CSV log reader + log options (identify, report, autotune; metrics' reader)
#   fuzz_model_json   model.json (fit_window, given, sampling) + its uncertainty (tune --robust)
#   fuzz_gains_json   gains.json + exports
#   fuzz_spec_json    spec.json (tune --spec) + validate/resolve
#   fuzz_signal_spec  simulate --input/--reference
#   fuzz_cli          option parsing and validation of every command (parse-only run_cli)
#   fuzz_wpilog       WPILog reader + join on time
#   fuzz_sysid_json   legacy SysId JSON reader + long-format CSV reader
#   fuzz_scale_expr   scale arithmetic (--time-scale, --input-scale, --output-scale)
# Corpora: corpus/<target>/; crashes found and fixed: regressions/<target>/. Run: scripts/fuzz.sh.
set(motortune_fuzz_targets csv model_json gains_json spec_json signal_spec cli wpilog sysid_json scale_expr)
# What each target links beyond its own file: only the layers it exercises, so that each builds early.
set(motortune_fuzz_libs_csv motortune_cli_lib)  # the command-line layer without main()
set(motortune_fuzz_libs_cli motortune_cli_lib)
set(motortune_fuzz_libs_model_json motortune_io motortune_tune)  # sample_plants
set(motortune_fuzz_libs_spec_json motortune_io motortune_tune)   # validate_spec, resolve_spec
set(motortune_fuzz_libs_gains_json motortune_io)
set(motortune_fuzz_libs_signal_spec motortune_io)
set(motortune_fuzz_libs_wpilog motortune_io)
set(motortune_fuzz_libs_sysid_json motortune_io)
set(motortune_fuzz_libs_scale_expr motortune_io)

if(MOTORTUNE_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MOTORTUNE_BUILD_FUZZERS needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Every project library is instrumented for coverage and sanitized, through the interface they all
  # link (no global flags); UB aborts instead of printing and going on, so the fuzzer sees it.
  set(motortune_fuzz_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_compile_options(motortune_cxx INTERFACE
    $<BUILD_INTERFACE:-fsanitize=fuzzer-no-link ${motortune_fuzz_sanitizers}>)
  target_link_options(motortune_cxx INTERFACE $<BUILD_INTERFACE:${motortune_fuzz_sanitizers}>)
  foreach(target ${motortune_fuzz_targets})
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${target} PRIVATE ${motortune_fuzz_libs_${target}} motortune_warnings)
  endforeach()
elseif(MOTORTUNE_BUILD_TESTS)
  foreach(target ${motortune_fuzz_targets})
    add_executable(fuzz_replay_${target} fuzz_${target}.cpp replay_main.cpp)
    target_link_libraries(fuzz_replay_${target} PRIVATE ${motortune_fuzz_libs_${target}} GTest::gtest
                          GTest::gtest_main motortune_warnings motortune_test_code)
    target_compile_definitions(fuzz_replay_${target} PRIVATE
      MOTORTUNE_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}"
      MOTORTUNE_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target}")
    add_test(NAME FuzzCrashSmoke.${target} COMMAND fuzz_replay_${target})
  endforeach()
endif()
