# GoogleTest suites, one folder per top-level folder, plus end-to-end command-line tests.
include(GoogleTest)

# robocoop_test(NAME SOURCES... LIBS lib...): one test executable, its tests registered with
# CTest one by one.
function(robocoop_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock
                        robocoop_options)
  target_compile_definitions(${name} PRIVATE
    ROBOCOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROBOCOOP_BINARY="$<TARGET_FILE:robocoop>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(engine)
add_subdirectory(environment)
add_subdirectory(behaviours)
add_subdirectory(agents)
add_subdirectory(interactions)
add_subdirectory(experiments)
add_subdirectory(cli)
add_subdirectory(fuzz)
