# Unit and integration tests (cmocka). Benchmarks live in bench/, not here.
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

set(AEV_SOURCE_DIR ${PROJECT_SOURCE_DIR})

function(aev_add_test name)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE aev PkgConfig::CMOCKA m)
  target_compile_definitions(${name} PRIVATE
    AEV_SOURCE_DIR="${AEV_SOURCE_DIR}"
    AEV_TEST_TMPDIR="${CMAKE_CURRENT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  # label unit: the cmocka tests, a few seconds in all (scripts/setup.sh
  # clang runs them alone)
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout"
                       LABELS unit)
endfunction()

aev_add_test(test_model)
aev_add_test(test_energy)
aev_add_test(test_vehicle)
aev_add_test(test_cycle)
aev_add_test(test_equip)
aev_add_test(test_metrics)
aev_add_test(test_couple_out)
aev_add_test(test_plot)
aev_add_test(test_epa)
aev_add_test(test_table)
aev_add_test(test_status)
target_link_libraries(test_couple_out PRIVATE PkgConfig::LIBXML2)

# The CLI end to end: exit codes, messages, JSON, traces.
add_test(NAME test_cli
  COMMAND ${CMAKE_COMMAND} -E env AEVSIM=$<TARGET_FILE:aevsim>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh ${AEV_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/cli)
# docs/cli.md is every command's --help as the program prints it.
add_test(NAME test_cli_reference
  COMMAND bash ${AEV_SOURCE_DIR}/scripts/cli-reference.sh $<TARGET_FILE:aevsim>
          ${AEV_SOURCE_DIR} --check)
# aevsim plot end to end: figure sizes, one line per vehicle, errors.
add_test(NAME test_plot_cli
  COMMAND ${CMAKE_COMMAND} -E env AEVSIM=$<TARGET_FILE:aevsim>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/test_plot.sh ${AEV_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/plot)

target_include_directories(test_equip PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_include_directories(test_couple_out PRIVATE ${PROJECT_SOURCE_DIR}/src)

# aevsim sumo end to end against the real SUMO (only when the shim is built).
if(AEV_HAVE_SUMO)
  add_test(NAME test_sumo COMMAND ${CMAKE_COMMAND} -E env AEVSIM=$<TARGET_FILE:aevsim> SUMO_HOME=/usr/share/sumo
           bash ${CMAKE_CURRENT_SOURCE_DIR}/test_sumo.sh ${AEV_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/sumo)
  set_tests_properties(test_sumo PROPERTIES TIMEOUT 600)
  # aevsim compare end to end (outputs, figures, statistics by hand, errors).
  add_test(NAME test_compare COMMAND ${CMAKE_COMMAND} -E env AEVSIM=$<TARGET_FILE:aevsim> SUMO_HOME=/usr/share/sumo
           bash ${CMAKE_CURRENT_SOURCE_DIR}/test_compare.sh ${AEV_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/compare)
  set_tests_properties(test_compare PROPERTIES TIMEOUT 300)
  # The examples of README.md, docs/reproduction.md and docs/gaps.md are this build's
  # output (numbers within one unit of their last printed digit).
  add_test(NAME test_docs_examples
           COMMAND ${CMAKE_COMMAND} -E env SUMO_HOME=/usr/share/sumo
                   python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_docs_examples.py
                   $<TARGET_FILE:aevsim> ${AEV_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/docs-examples)
  set_tests_properties(test_docs_examples PROPERTIES TIMEOUT 600)
  # docs/gaps.md's claims: SUMO's battery device alone against aevsim.
  add_test(NAME test_gaps
           COMMAND ${CMAKE_COMMAND} -E env SUMO_HOME=/usr/share/sumo
                   python3 ${AEV_SOURCE_DIR}/scripts/show-gaps.py --check
                   --aevsim $<TARGET_FILE:aevsim>
                   --outdir ${CMAKE_CURRENT_BINARY_DIR}/gaps)
  set_tests_properties(test_gaps PROPERTIES TIMEOUT 300)
endif()

# A SUMO shim without SUMO that plays scripted values and failures, and the
# fault tests: the fake shim's NaN speeds, slopes and throws, and the real
# SUMO killed, refused, failing mid-run and interrupted.
add_library(fake_sumo_shim MODULE fake_sumo_shim.c)
target_include_directories(fake_sumo_shim PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fake_sumo_shim PRIVATE m)
# aev_couple_run's contract on a stop, on the fake shim.
aev_add_test(test_couple_run)
target_compile_definitions(test_couple_run PRIVATE
  AEV_FAKE_SHIM="$<TARGET_FILE:fake_sumo_shim>")
add_dependencies(test_couple_run fake_sumo_shim)
add_test(NAME test_faults
  COMMAND ${CMAKE_COMMAND} -E env AEVSIM=$<TARGET_FILE:aevsim>
          FAKE_SHIM=$<TARGET_FILE:fake_sumo_shim> SUMO_HOME=/usr/share/sumo
          AEV_HAVE_SUMO=$<BOOL:${AEV_HAVE_SUMO}>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/test_faults.sh ${AEV_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/faults)
set_tests_properties(test_faults PROPERTIES TIMEOUT 300)

# aevsim under valgrind memcheck (tests/valgrind.supp): cycle, validate with
# its figure, sumo on the grid with both backends and on the hilly net, a
# small compare. Not in a sanitizer build (valgrind and ASan do not mix).
if(NOT AEV_SANITIZE)
  add_test(NAME test_valgrind
    COMMAND ${CMAKE_COMMAND} -E env AEVSIM=$<TARGET_FILE:aevsim>
            SUMO_HOME=/usr/share/sumo
            bash ${CMAKE_CURRENT_SOURCE_DIR}/test_valgrind.sh ${AEV_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/valgrind)
  set_tests_properties(test_valgrind PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
endif()

# PLplot's cairo driver brings fontconfig's process-long cache (lsan.supp):
# every test whose runs may draw a figure.
set(AEV_LSAN_TESTS test_plot test_plot_cli test_cli test_faults)
if(AEV_HAVE_SUMO)
  list(APPEND AEV_LSAN_TESTS test_sumo test_compare test_docs_examples test_gaps)
endif()
set_property(TEST ${AEV_LSAN_TESTS} APPEND PROPERTY ENVIRONMENT
  "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
if(AEV_SANITIZE AND AEV_HAVE_SUMO)
  # LeakSanitizer's own tracer crashes (signal 11 in its stop-the-world step)
  # at the end of the longer libsumo runs of test_sumo (grid to 900 s), so
  # test_sumo runs there with AddressSanitizer and UBSan but without the leak
  # check; test_compare keeps it. A valgrind run of a coupled scenario is
  # the leak check those runs still lack.
  set_property(TEST test_sumo APPEND PROPERTY ENVIRONMENT
    "AEV_SANITIZED=1" "ASAN_OPTIONS=detect_leaks=0")
  # The README's grid run goes to 2019 s: the same tracer crash.
  set_property(TEST test_docs_examples APPEND PROPERTY ENVIRONMENT
    "ASAN_OPTIONS=detect_leaks=0")
endif()
