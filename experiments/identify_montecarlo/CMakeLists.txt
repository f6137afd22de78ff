# Monte-Carlo check of the identification's uncertainty (see README.md).
add_executable(identify_montecarlo identify_montecarlo.cpp)
target_link_libraries(identify_montecarlo PRIVATE motortune_all motortune_warnings)
# The issue's criteria as tests (the program exits 1 when one is missed), seeded, so the figures are
# the same on every run. 200 seeds: with 100 the sampling error of bias/σ is 0.1, and seeds 1–100
# came within 0.002 of the 0.2 limit where seeds 1–200 stay below 0.14 (about 3 s and 7 s, Release).
if(MOTORTUNE_BUILD_TESTS)
  add_test(NAME IdentifyMonteCarlo.OpenLoopStaircase COMMAND identify_montecarlo 200 3)
  add_test(NAME IdentifyMonteCarlo.ClosedLoopPd COMMAND identify_montecarlo 200 8 closed)
endif()
