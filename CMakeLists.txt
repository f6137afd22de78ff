cmake_minimum_required(VERSION 3.22)
project(motortune VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "DC-motor identification, PID tuning and reports")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MOTORTUNE_BUILD_TESTS "Build the unit tests" ON)
option(MOTORTUNE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)

# Warnings live on an interface target that every project target links, not in global flags.
add_library(motortune_warnings INTERFACE)
target_compile_options(motortune_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)
add_library(motortune_cxx INTERFACE)
target_compile_features(motortune_cxx INTERFACE cxx_std_20)

# Layer 1 — pure numerics: standard library and Eigen only.
# Each layer is the .cpp files of its folder (CONFIGURE_DEPENDS: a new file is picked up on rebuild).
file(GLOB core_sources CONFIGURE_DEPENDS src/core/*.cpp)
file(GLOB io_sources CONFIGURE_DEPENDS src/io/*.cpp)
file(GLOB identify_sources CONFIGURE_DEPENDS src/identify/*.cpp)
file(GLOB tune_sources CONFIGURE_DEPENDS src/tune/*.cpp)
file(GLOB cli_sources CONFIGURE_DEPENDS src/cli/*.cpp)

add_library(motortune_core STATIC ${core_sources})
target_include_directories(motortune_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(motortune_core PUBLIC motortune_cxx Eigen3::Eigen PRIVATE motortune_warnings)

# Layer 2 — file formats (CSV, JSON, signal specs).
add_library(motortune_io STATIC ${io_sources})
target_link_libraries(motortune_io PUBLIC motortune_core nlohmann_json::nlohmann_json
                      PRIVATE motortune_warnings)

# Layer 3a — identification, one file per stage (src/identify). Only the shooting fit includes Ceres:
# shooting_fit.cpp and the cost functions' instantiations, one per friction model in generated/ so
# that they compile in parallel. They form an object library of their own, the only target that
# compiles with Ceres; the stages link Ceres only (LINK_ONLY), and ctest's CeresConfinement check
# (cmake/check_confinement.cmake) fails on an #include <ceres/...> anywhere else.
set(identify_ceres_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/identify/shooting_fit.cpp)
file(GLOB identify_generated_sources CONFIGURE_DEPENDS src/identify/generated/*.cpp)
list(REMOVE_ITEM identify_sources ${identify_ceres_sources})
add_library(motortune_shooting OBJECT ${identify_ceres_sources} ${identify_generated_sources})
target_link_libraries(motortune_shooting PRIVATE motortune_core Ceres::ceres motortune_warnings)
add_library(motortune_identify STATIC ${identify_sources} $<TARGET_OBJECTS:motortune_shooting>)
target_link_libraries(motortune_identify PUBLIC motortune_core
                      PRIVATE motortune_warnings $<LINK_ONLY:Ceres::ceres>)

# Layer 3b — tuning. Only its search (tune.cpp) includes NLopt: an object library of its own, the only
# target that compiles with NLopt; the rest of the layer (spec, scoring, baselines, presets) links it
# only (LINK_ONLY), and ctest's NloptConfinement fails on an #include <nlopt...> anywhere else.
set(tune_nlopt_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/tune/tune.cpp)
list(REMOVE_ITEM tune_sources ${tune_nlopt_sources})
add_library(motortune_search OBJECT ${tune_nlopt_sources})
target_link_libraries(motortune_search PRIVATE motortune_core NLopt::nlopt motortune_warnings)
add_library(motortune_tune STATIC ${tune_sources} $<TARGET_OBJECTS:motortune_search>)
target_link_libraries(motortune_tune PUBLIC motortune_core
                      PRIVATE motortune_warnings $<LINK_ONLY:NLopt::nlopt>)

# Layer 4 — the HTML report (SVG plots drawn here: no plotting package needed at run time): analysis and
# rendering over the documents (io) and the vocabulary (core: tune_spec.hpp, identify_types.hpp). It
# re-simulates with the core simulator; what only identify or tune can compute (the fit traces, the robust
# tuning's sampled plants) its caller passes in (report.hpp ReportInputs). It links neither Ceres nor
# NLopt: ctest's ReportConfinement check (cmake/check_report_confinement.cmake) fails otherwise.
file(GLOB report_sources CONFIGURE_DEPENDS src/report/*.cpp)
add_library(motortune_report STATIC ${report_sources})
target_link_libraries(motortune_report PUBLIC motortune_io PRIVATE motortune_warnings)

# Thin command-line layer: the commands as a library (run_cli, also driven by the CLI fuzz target in
# parse-only mode) and main() on top, so the commands compile once.
set(cli_library_sources ${cli_sources})
list(FILTER cli_library_sources EXCLUDE REGEX "/main\\.cpp$")
add_library(motortune_cli_lib STATIC ${cli_library_sources})
target_include_directories(motortune_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/cli)
target_link_libraries(motortune_cli_lib PUBLIC motortune_report motortune_identify motortune_tune CLI11::CLI11
                      PRIVATE motortune_warnings)
add_executable(motortune_cli src/cli/main.cpp)
set_target_properties(motortune_cli PROPERTIES OUTPUT_NAME motortune)
target_link_libraries(motortune_cli PRIVATE motortune_cli_lib motortune_warnings)
# Ceres logs some solver failures through glog even when told to be silent; the command line
# reports outcomes itself, so it raises glog's threshold (the library leaves global logging alone).
if(TARGET glog::glog)
  target_link_libraries(motortune_cli PRIVATE glog::glog)
  target_compile_definitions(motortune_cli PRIVATE MOTORTUNE_HAVE_GLOG=1)
endif()

# Everything of the library: what an installed package's users link (motortune::motortune), and what
# the tests, benchmarks and experiments link in-tree (motortune_all).
add_library(motortune INTERFACE)
target_link_libraries(motortune INTERFACE motortune_io motortune_report motortune_identify
                      motortune_tune)
add_library(motortune::motortune ALIAS motortune)
add_library(motortune_all ALIAS motortune)

# Sanitizer builds (CI's second build directory): one switch, on the interface every target links.
option(MOTORTUNE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
if(MOTORTUNE_SANITIZE)
  set(motortune_sanitizer_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined
      -fno-omit-frame-pointer)
  target_compile_options(motortune_cxx INTERFACE $<BUILD_INTERFACE:${motortune_sanitizer_flags}>)
  target_link_options(motortune_cxx INTERFACE $<BUILD_INTERFACE:${motortune_sanitizer_flags}>)
  # Targets that do not link the library (none today) would miss the flags; the CLI links it.
endif()

# `cmake --install`: the static libraries, the public headers, the CLI, and a package config so that
# `find_package(motortune)` gives motortune::motortune (tests/consumer builds against it in CI).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set_target_properties(motortune_core PROPERTIES EXPORT_NAME core)
set_target_properties(motortune_io PROPERTIES EXPORT_NAME io)
set_target_properties(motortune_identify PROPERTIES EXPORT_NAME identify)
set_target_properties(motortune_tune PROPERTIES EXPORT_NAME tune)
set_target_properties(motortune_report PROPERTIES EXPORT_NAME report)
set_target_properties(motortune_cxx PROPERTIES EXPORT_NAME cxx)
set_target_properties(motortune_warnings PROPERTIES EXPORT_NAME warnings)
install(TARGETS motortune motortune_core motortune_io motortune_identify motortune_tune
                motortune_report motortune_cxx motortune_warnings
        EXPORT motortune_targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS motortune_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/motortune DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(motortune_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/motortune)
install(EXPORT motortune_targets NAMESPACE motortune:: FILE motortune-targets.cmake
        DESTINATION ${motortune_cmake_dir})
configure_package_config_file(cmake/motortune-config.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/motortune-config.cmake INSTALL_DESTINATION ${motortune_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/motortune-config-version.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/motortune-config.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/motortune-config-version.cmake
        DESTINATION ${motortune_cmake_dir})

# Every library `target` links, directly or through the libraries it links (their INTERFACE_LINK_LIBRARIES,
# $<LINK_ONLY:…> unwrapped, aliases resolved): what ReportConfinement checks.
function(motortune_link_closure target out)
  set(seen "")
  set(queue ${target})
  while(queue)
    list(POP_FRONT queue item)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" item "${item}")
    if(item STREQUAL "" OR item MATCHES "^\\$<" OR item IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${item})
    if(NOT TARGET ${item})
      continue()
    endif()
    get_target_property(aliased ${item} ALIASED_TARGET)
    if(aliased)
      list(APPEND queue ${aliased})
      continue()
    endif()
    get_target_property(type ${item} TYPE)
    set(deps "")
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(direct ${item} LINK_LIBRARIES)
      if(direct)
        list(APPEND deps ${direct})
      endif()
    endif()
    get_target_property(interface ${item} INTERFACE_LINK_LIBRARIES)
    if(interface)
      list(APPEND deps ${interface})
    endif()
    list(APPEND queue ${deps})
  endwhile()
  list(REMOVE_ITEM seen ${target})
  set(${out} ${seen} PARENT_SCOPE)
endfunction()

if(MOTORTUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_test(NAME CeresConfinement COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
           -DCHECK=ceres -P ${PROJECT_SOURCE_DIR}/cmake/check_confinement.cmake)
  add_test(NAME NloptConfinement COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
           -DCHECK=nlopt -P ${PROJECT_SOURCE_DIR}/cmake/check_confinement.cmake)
  motortune_link_closure(motortune_report report_links)
  string(REPLACE ";" "," report_links "${report_links}")
  add_test(NAME ReportConfinement COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
           -DREPORT_LINKS=${report_links} -P ${PROJECT_SOURCE_DIR}/cmake/check_report_confinement.cmake)
endif()
# libFuzzer targets (clang; scripts/fuzz.sh). Off: tests/ replays their corpora as ordinary tests.
option(MOTORTUNE_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
if(MOTORTUNE_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
if(MOTORTUNE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
option(MOTORTUNE_BUILD_EXPERIMENTS "Build the experiment programs in experiments/" ON)
if(MOTORTUNE_BUILD_EXPERIMENTS)
  add_subdirectory(experiments)
endif()
