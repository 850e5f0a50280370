cmake_minimum_required(VERSION 3.20)
project(aevsim VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(AEV_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(AEV_BUILD_TESTS "Build the test suite" ON)
option(AEV_FUZZ "Build the libFuzzer targets (needs clang; fuzz/)" OFF)

add_compile_options(-Wall -Wextra -Werror -Wshadow
  $<$<COMPILE_LANGUAGE:C>:-Wstrict-prototypes>)
# -O3 for the optimised builds; with LTO the link step generates the code,
# so it gets the same flags (nothing here reads errno from libm).
foreach(cfg RELEASE RELWITHDEBINFO)
  string(REPLACE "-O2" "-O3" CMAKE_C_FLAGS_${cfg} "${CMAKE_C_FLAGS_${cfg}}")
endforeach()
add_link_options($<$<NOT:$<CONFIG:Debug>>:-fno-math-errno>)
if(AEV_SANITIZE)
  # No recovery: the first report ends the process, so the test fails.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Link-time optimisation lets the powertrain step inline its small component
# functions across files: half the instructions per step (docs/performance.md).
include(CheckIPOSupported)
check_ipo_supported(RESULT AEV_IPO_OK OUTPUT AEV_IPO_MSG LANGUAGES C)
if(AEV_IPO_OK AND NOT AEV_SANITIZE)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)

# ---- the pure model: no I/O, no allocation, no dependencies but libm ----
add_library(aev_model STATIC
  src/status.c
  src/model/limits.c
  src/model/driver.c
  src/model/motor.c
  src/model/transmission.c
  src/model/body.c
  src/model/battery.c
  src/model/powertrain.c
  src/model/metrics.c
  src/model/epa_check.c)
target_include_directories(aev_model PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(aev_model PUBLIC m)
# The model never reads errno from libm; without this, every sqrt keeps a
# call path for errno on the hot step.
target_compile_options(aev_model PRIVATE -fno-math-errno)
set_target_properties(aev_model PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ---- libaev: model + I/O edges + run drivers ----
add_library(aev STATIC
  src/io/vehicle_xml.c
  src/io/cycle.c
  src/io/epa_csv.c
  src/io/cycle_data.c
  src/io/trace_csv.c
  src/io/table_csv.c
  src/app/run.c
  src/app/paper.c
  src/app/equip.c
  src/app/couple.c
  src/app/compare.c
  src/app/compare_report.c
  src/app/validate.c
  src/io/sumocfg.c
  src/io/couple_out.c
  src/io/fsutil.c
  src/io/plot.c)
target_include_directories(aev PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(aev PUBLIC aev_model ${CMAKE_DL_LIBS}
  PRIVATE PkgConfig::LIBXML2 PkgConfig::PLPLOT)

# ---- the command-line tool: a client of the public API only ----
add_executable(aevsim
  src/cli/main.c
  src/cli/cli_common.c
  src/cli/cmd_cycle.c
  src/cli/cmd_perf.c
  src/cli/cmd_paper.c
  src/cli/cmd_sumo.c
  src/cli/cli_sumo.c
  src/cli/cmd_compare.c
  src/cli/cmd_validate.c
  src/cli/cmd_plot.c)
target_link_libraries(aevsim PRIVATE aev PkgConfig::JANSSON)
target_compile_definitions(aevsim PRIVATE
  AEV_DEFAULT_VEHICLE="${PROJECT_SOURCE_DIR}/vehicles/paper-aev.xml"
  AEV_DEFAULT_ASSUMPTIONS="${PROJECT_SOURCE_DIR}/vehicles/epa-generic.xml")

# ---- the SUMO shim: the only C++, a shared library loaded with dlopen ----
# Built when Debian's sumo package (libsumocpp, libtracicpp, headers, CMake
# package) is installed; without it aevsim still builds and says so when a
# SUMO run is asked for.
find_package(SUMO CONFIG QUIET PATHS /usr/share/sumo/cmake)
if(SUMO_FOUND OR TARGET SUMO::libsumocpp)
  enable_language(CXX)
  set(AEV_HAVE_SUMO ON)
  foreach(backend libsumo traci)
    add_library(aev_shim_${backend} OBJECT src/sumo/shim.cpp)
    target_include_directories(aev_shim_${backend} PRIVATE src)
    set_target_properties(aev_shim_${backend} PROPERTIES
      CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON POSITION_INDEPENDENT_CODE ON
      CXX_VISIBILITY_PRESET hidden)
  endforeach()
  target_compile_definitions(aev_shim_libsumo PRIVATE AEV_SHIM_TRACI=0)
  target_compile_definitions(aev_shim_traci PRIVATE AEV_SHIM_TRACI=1)
  target_link_libraries(aev_shim_libsumo PRIVATE SUMO::libsumocpp)
  target_link_libraries(aev_shim_traci PRIVATE SUMO::libtracicpp)
  # status.c: the shim cuts a message too long for its buffer as
  # aev_error_set cuts one (aev__format_cut), hidden inside the library.
  add_library(aev_sumo SHARED src/sumo/shim_entry.cpp src/status.c
    $<TARGET_OBJECTS:aev_shim_libsumo> $<TARGET_OBJECTS:aev_shim_traci>)
  target_include_directories(aev_sumo PRIVATE src include)
  set_target_properties(aev_sumo PROPERTIES CXX_STANDARD 17 C_STANDARD 11
    CXX_VISIBILITY_PRESET hidden C_VISIBILITY_PRESET hidden)
  target_link_libraries(aev_sumo PRIVATE SUMO::libsumocpp SUMO::libtracicpp)
  add_dependencies(aevsim aev_sumo)
else()
  message(STATUS "SUMO not found: building aevsim without the SUMO shim")
endif()

# ---- benchmarks (never part of ctest) ----
add_executable(bench_step bench/bench_step.c)
target_link_libraries(bench_step PRIVATE aev)

if(AEV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  # One ctest case per file of tests/bad-input/ (exit code and message).
  if(EXISTS ${PROJECT_SOURCE_DIR}/tests/bad-input/CMakeLists.txt)
    add_subdirectory(tests/bad-input)
  endif()
endif()
# The fuzz targets (with AEV_FUZZ and clang) and, in every test build, the
# replay of their seed corpus and crash regressions through the loaders.
if(EXISTS ${PROJECT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
