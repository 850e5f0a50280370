# The fuzz harnesses of the loaders (docs/fuzzing.md).
#
# Every test build (AEV_BUILD_TESTS, any compiler) links each harness with
# replay_main.c into replay_<target> and runs it over the committed seed
# corpus and crash regressions: ctest -R fuzz_replay.
#
# With AEV_FUZZ (clang only) each harness is also linked with libFuzzer into
# fuzz_<target>, and libaev and its model are instrumented for coverage,
# AddressSanitizer and UBSan (UB aborts, so the fuzzer sees it):
#   CC=clang-14 CXX=clang++-14 cmake -B build-fuzz -DAEV_FUZZ=ON \
#     -DAEV_BUILD_TESTS=OFF
#   cmake --build build-fuzz -j2 --target aev_fuzz_all
# scripts/fuzz.sh does this and runs each target for a bounded time.

set(AEV_FUZZ_TARGETS vehicle_xml cycle_csv epa_csv table_csv sumo_xml)
set(AEV_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})

if(AEV_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR
      "AEV_FUZZ needs clang (libFuzzer), not ${CMAKE_C_COMPILER_ID}: "
      "configure a fresh build folder with CC=clang-14 CXX=clang++-14")
  endif()
  set(AEV_FUZZ_SAN -fsanitize=address,undefined -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
  # Coverage and sanitizers in the code under test; whatever links libaev
  # (tests, aevsim) gets the sanitizer runtimes, which also provide the
  # coverage hooks outside libFuzzer. Coverage instrumentation and LTO do
  # not mix with a static library, so no IPO here.
  foreach(lib aev aev_model)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link
      ${AEV_FUZZ_SAN})
    target_link_options(${lib} INTERFACE ${AEV_FUZZ_SAN})
    set_target_properties(${lib} PROPERTIES INTERPROCEDURAL_OPTIMIZATION OFF)
  endforeach()
  add_custom_target(aev_fuzz_all)
  foreach(t ${AEV_FUZZ_TARGETS})
    add_executable(fuzz_${t} fuzz_${t}.c)
    target_link_libraries(fuzz_${t} PRIVATE aev m)
    # sumo_xml reaches private loaders (src/app/equip.h), as the tests do.
    target_include_directories(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer ${AEV_FUZZ_SAN})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer ${AEV_FUZZ_SAN})
    set_target_properties(fuzz_${t} PROPERTIES
      INTERPROCEDURAL_OPTIMIZATION OFF)
    add_dependencies(aev_fuzz_all fuzz_${t})
  endforeach()
endif()

if(AEV_BUILD_TESTS)
  foreach(t ${AEV_FUZZ_TARGETS})
    add_executable(replay_${t} fuzz_${t}.c replay_main.c)
    target_link_libraries(replay_${t} PRIVATE aev m)
    target_include_directories(replay_${t} PRIVATE ${PROJECT_SOURCE_DIR}/src)
    if(AEV_FUZZ)
      target_compile_options(replay_${t} PRIVATE ${AEV_FUZZ_SAN})
      set_target_properties(replay_${t} PROPERTIES
        INTERPROCEDURAL_OPTIMIZATION OFF)
    endif()
    add_test(NAME fuzz_replay_${t}
      COMMAND replay_${t} ${AEV_FUZZ_DIR}/corpus/${t}
              --optional ${AEV_FUZZ_DIR}/regress/${t})
    # The whole replay takes well under a second; a regression of a hang
    # (fuzz/regress/vehicle_xml/billion-laughs-timeout.xml) fails here.
    set_tests_properties(fuzz_replay_${t} PROPERTIES TIMEOUT 120)
  endforeach()
endif()
