find_package(benchmark REQUIRED)

# One benchmark program per module: benchmarks/bench_<module>.cpp.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE motortune_all benchmark::benchmark motortune_warnings)
  target_compile_definitions(${name} PRIVATE
    MOTORTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MOTORTUNE_SHARED_DATASETS="${PROJECT_SOURCE_DIR}/../shared/datasets")
endforeach()
