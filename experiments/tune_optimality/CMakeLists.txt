# Optimality of `motortune tune`: dense grid + multi-start polish ground truth (see README.md).
add_executable(tune_optimality tune_optimality.cpp)
target_link_libraries(tune_optimality PRIVATE motortune_all motortune_warnings)
