# Monte-Carlo check of the identification's uncertainty (see README.md).
add_executable(identify_montecarlo identify_montecarlo.cpp)
target_link_libraries(identify_montecarlo PRIVATE motortune_all motortune_warnings)
