# A project outside motortune's tree that uses the installed package the way a user would:
#   cmake -S tests/consumer -B <dir> -DCMAKE_PREFIX_PATH=<install prefix>
# tests/CMakeLists.txt runs install → configure → build → run as the ctest test InstallConsumer.
cmake_minimum_required(VERSION 3.22)
project(motortune_consumer LANGUAGES CXX)

find_package(motortune 0.1 REQUIRED)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE motortune::motortune)
