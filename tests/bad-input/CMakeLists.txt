# tests/bad-input: one ctest case per row of cases.tsv (bad_input.ID), each
# checking aevsim's exit status and message for one wrong input (run.sh).
# Rows that need SUMO are registered only when the SUMO shim is built; rows
# that need a non-root user are skipped (exit 77) when run as root.
set(AEV_BAD_INPUT_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(AEV_BAD_INPUT_WORK ${CMAKE_CURRENT_BINARY_DIR}/work)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${AEV_BAD_INPUT_DIR}/cases.tsv)

# Only the first two columns are taken, as one string each: the rest of a
# row (keywords with '[' and ']') would upset CMake's list splitting.
file(READ ${AEV_BAD_INPUT_DIR}/cases.tsv aev_bad_input_text)
# A newline before every row, the first one too, and none is matched within
# one (MATCHALL's ^ would match where the previous match ended).
string(REGEX MATCHALL "\n[a-z0-9][a-z0-9-]*\t[a-z,-]*\t" aev_bad_input_rows
       "\n${aev_bad_input_text}")
set(aev_bad_input_tests)
foreach(row IN LISTS aev_bad_input_rows)
  string(REGEX MATCH "([a-z0-9][a-z0-9-]*)\t([a-z,-]*)\t" row "${row}")
  set(id ${CMAKE_MATCH_1})
  set(needs ${CMAKE_MATCH_2})
  if(id STREQUAL "id")
    continue() # the header
  endif()
  if(needs MATCHES "(^|,)sumo(,|$)" AND NOT AEV_HAVE_SUMO)
    continue()
  endif()
  add_test(NAME bad_input.${id}
    COMMAND ${CMAKE_COMMAND} -E env AEVSIM=$<TARGET_FILE:aevsim>
            SUMO_HOME=/usr/share/sumo
            bash ${AEV_BAD_INPUT_DIR}/run.sh --case ${id} ${PROJECT_SOURCE_DIR}
            ${AEV_BAD_INPUT_WORK})
  list(APPEND aev_bad_input_tests bad_input.${id})
endforeach()

if(aev_bad_input_tests)
  set_tests_properties(${aev_bad_input_tests} PROPERTIES
    SKIP_RETURN_CODE 77
    TIMEOUT 600
    LABELS bad_input)
  # As for the CLI tests (tests/CMakeLists.txt): in the AEV_SANITIZE build,
  # fontconfig (PLplot's cairo driver) and SUMO keep process-long caches.
  set_property(TEST ${aev_bad_input_tests} APPEND PROPERTY ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0")
endif()
