# Fuzzing harnesses, one per reader (README.md here). With A2B_FUZZ (clang):
# fuzz_<name> linked with libFuzzer, and the core instrumented for coverage;
# run them with tests/fuzz/run.sh. With A2B_TESTS: fuzz_replay_<name>, the
# same harness fed every file of its seed and regression corpora, as a CTest.
set(A2B_FUZZ_HARNESSES audio model openpose midi rig npy)

if(A2B_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "A2B_FUZZ needs clang (libFuzzer); tests/fuzz/run.sh configures it")
  endif()
  # -Wno-pass-failed: clang reports every `omp simd` loop that the sanitizers
  # keep from vectorising.
  foreach(library ${A2B_CORE_LIBRARIES})
    target_compile_options(${library} PRIVATE -fsanitize=fuzzer-no-link -Wno-pass-failed)
  endforeach()
endif()

foreach(name ${A2B_FUZZ_HARNESSES})
  if(A2B_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE a2b_core)
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
  if(A2B_TESTS)
    add_executable(fuzz_replay_${name} fuzz_${name}.cpp replay_main.cpp)
    target_link_libraries(fuzz_replay_${name} PRIVATE a2b_core)
    # A harness without a regression folder has had no finding to keep.
    set(corpora ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
      list(APPEND corpora ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    endif()
    add_test(NAME fuzz_replay_${name} COMMAND fuzz_replay_${name} ${corpora})
    set_tests_properties(fuzz_replay_${name} PROPERTIES TIMEOUT 60
      ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
  endif()
endforeach()
