cmake_minimum_required(VERSION 3.25)
project(robocoop VERSION 0.11.0 DESCRIPTION "Autonomous navigation of swarms of cooperative mobile robots"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ROBOCOOP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ROBOCOOP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ROBOCOOP_BUILD_BENCH "Build the Google Benchmark programs" ON)

# Dependencies: Debian 12 packages only (DESIGN.md §2); scripts/bootstrap.sh installs them.
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(NLopt 2.7 REQUIRED)

# Warnings and sanitizers apply to every robocoop target through this interface library.
add_library(robocoop_options INTERFACE)
target_compile_options(robocoop_options INTERFACE -Wall -Wextra -Wpedantic)
target_compile_definitions(robocoop_options INTERFACE ROBOCOOP_VERSION="${PROJECT_VERSION}")
if(ROBOCOOP_SANITIZE)
  target_compile_options(robocoop_options INTERFACE -fsanitize=address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(robocoop_options INTERFACE -fsanitize=address,undefined)
endif()

# One library per top-level folder; dependencies point one way (DESIGN.md §1):
#   environment <- agents -> behaviours,  experiments -> everything.
add_subdirectory(engine)
add_subdirectory(behaviours)
add_subdirectory(environment)
add_subdirectory(agents)
add_subdirectory(interactions)
add_subdirectory(experiments)

if(ROBOCOOP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ROBOCOOP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
