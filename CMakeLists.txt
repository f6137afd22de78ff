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

# Layer 3a — identification: the only code that includes Ceres (kept to few translation units,
# because Ceres headers compile slowly).
add_library(motortune_identify STATIC ${identify_sources})
target_link_libraries(motortune_identify PUBLIC motortune_core PRIVATE Ceres::ceres motortune_warnings)

# Layer 3b — tuning: the only code that includes NLopt.
add_library(motortune_tune STATIC ${tune_sources})
target_link_libraries(motortune_tune PUBLIC motortune_core PRIVATE NLopt::nlopt motortune_warnings)

# Layer 4 — the HTML report (SVG plots drawn here: no plotting package needed at run time). It sits on
# top: it re-simulates and re-evaluates the documents it reports on.
file(GLOB report_sources CONFIGURE_DEPENDS src/report/*.cpp)
add_library(motortune_report STATIC ${report_sources})
target_link_libraries(motortune_report PUBLIC motortune_io motortune_identify motortune_tune
                      PRIVATE motortune_warnings)

# Thin command-line layer.
add_executable(motortune_cli ${cli_sources})
set_target_properties(motortune_cli PROPERTIES OUTPUT_NAME motortune)
target_link_libraries(motortune_cli PRIVATE motortune_report CLI11::CLI11 motortune_warnings)
# Ceres logs some solver failures through glog even when told to be silent; the command line
# reports outcomes itself, so it raises glog's threshold (the library leaves global logging alone).
if(TARGET glog::glog)
  target_link_libraries(motortune_cli PRIVATE glog::glog)
  target_compile_definitions(motortune_cli PRIVATE MOTORTUNE_HAVE_GLOG=1)
endif()

# Everything of the library, for tests, benchmarks and experiments.
add_library(motortune_all INTERFACE)
target_link_libraries(motortune_all INTERFACE motortune_io motortune_report motortune_identify
                      motortune_tune)

if(MOTORTUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MOTORTUNE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
option(MOTORTUNE_BUILD_EXPERIMENTS "Build the experiment programs in experiments/" ON)
if(MOTORTUNE_BUILD_EXPERIMENTS)
  add_subdirectory(experiments)
endif()
