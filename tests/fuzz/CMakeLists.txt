# The fuzz targets (fuzz_scene.cpp, fuzz_checkpoint.cpp). With -DTIDESPH_FUZZ=ON (Clang, as
# run/bench fuzz configures build-fuzz/) they are libFuzzer programs over an instrumented
# library; in the ordinary build each is linked with replay_main.cpp, and the unit tests replay
# every input that was once a finding, and the seed scenes, through it.
set(fuzz_targets scene checkpoint)
if(TIDESPH_FUZZ)
  foreach(target ${fuzz_targets})
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_link_libraries(fuzz_${target} PRIVATE tidesph_lib tidesph_warnings)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  endforeach()
else()
  foreach(target ${fuzz_targets})
    add_executable(fuzz_${target}_replay fuzz_${target}.cpp replay_main.cpp)
    target_link_libraries(fuzz_${target}_replay PRIVATE tidesph_lib tidesph_warnings)
  endforeach()
  add_test(NAME fuzz_regressions_scene
           COMMAND fuzz_scene_replay ${CMAKE_CURRENT_SOURCE_DIR}/regressions/scene
                   ${PROJECT_SOURCE_DIR}/run/scenes)
  add_test(NAME fuzz_regressions_checkpoint
           COMMAND fuzz_checkpoint_replay ${CMAKE_CURRENT_SOURCE_DIR}/regressions/checkpoint)
  set_tests_properties(fuzz_regressions_scene fuzz_regressions_checkpoint PROPERTIES
                       ENVIRONMENT "${TIDESPH_TEST_ENV}")
  tidesph_label(unit 120 fuzz_regressions_scene fuzz_regressions_checkpoint)
endif()
