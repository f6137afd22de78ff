# Does identify's reported σ cover the spread across parts of real logs (see README.md)?
add_executable(identify_realdata identify_realdata.cpp)
target_link_libraries(identify_realdata PRIVATE motortune_all motortune_warnings)
target_include_directories(identify_realdata PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/dataset_logs.hpp
target_compile_definitions(identify_realdata PRIVATE
  MOTORTUNE_SHARED_DATASETS="${PROJECT_SOURCE_DIR}/../shared/datasets")
