# The rosbridge decoder's fuzz target. Built with the suite's compiler as a replay of the seed
# corpus (a CTest test); scripts/fuzz.sh builds it with clang's libFuzzer and fuzzes it.
add_executable(fuzz_rosbridge_replay fuzz_rosbridge_decode.cpp)
target_compile_definitions(fuzz_rosbridge_replay PRIVATE ROBOCOOP_FUZZ_REPLAY_MAIN)
target_link_libraries(fuzz_rosbridge_replay PRIVATE robocoop_environment robocoop_options)
add_test(NAME Fuzz.RosbridgeDecoderReplaysItsCorpus
         COMMAND fuzz_rosbridge_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set_tests_properties(Fuzz.RosbridgeDecoderReplaysItsCorpus PROPERTIES TIMEOUT 120)
