find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(hstool_unit
  unit/test_loader.cpp
  unit/test_multibody.cpp
  unit/test_output.cpp
  unit/test_impact.cpp
  unit/test_iso15066.cpp
  unit/test_cover.cpp
  unit/test_passive_select.cpp
  unit/test_manipulability.cpp
  unit/test_recovery.cpp
  unit/test_admittance.cpp
  unit/test_impedance.cpp
  unit/test_task_axes.cpp
  unit/test_impact_reduced.cpp
  unit/test_impact_bottoming.cpp
  unit/test_robustness.cpp
  unit/test_numerics.cpp
  unit/test_linear_segment.cpp
  unit/test_sweep_runner.cpp
  unit/test_json_reader.cpp
  unit/test_drive_payload.cpp
  unit/test_ur3e_published_inertia.cpp
  unit/test_urdf.cpp
  unit/test_assess.cpp
  unit/test_assess_report.cpp
  unit/test_kinematics.cpp
)
target_link_libraries(hstool_unit PRIVATE hstool GTest::gtest_main)
target_compile_definitions(hstool_unit PRIVATE HSTOOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(hstool_unit PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)  # tests of internal pieces (lib/src/*/…hpp)
target_compile_options(hstool_unit PRIVATE ${HSTOOL_WARNINGS})
# Orocos KDL: a test-only, independent dynamics library for the URDF cross-check (test_urdf.cpp). Its
# CMake config has no imported target: a plain library name and the Eigen include directory.
find_package(orocos_kdl REQUIRED)
find_path(HSTOOL_KDL_INCLUDE_DIR kdl/tree.hpp REQUIRED)
target_include_directories(hstool_unit SYSTEM PRIVATE ${HSTOOL_KDL_INCLUDE_DIR} ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(hstool_unit PRIVATE ${orocos_kdl_LIBRARIES} urdfdom::urdfdom_model)
gtest_discover_tests(hstool_unit TEST_PREFIX "unit." DISCOVERY_TIMEOUT 60)

add_executable(hs-compare cli/compare.cpp)
target_link_libraries(hs-compare PRIVATE nlohmann_json::nlohmann_json)

# hs_cli_test(NAME ARGS a b c [EXIT n] [EXPECTED file] [REL r] [ABS a] [STDERR_HAS s1 s2] [STDERR_NOT s1 s2]
#             [STDOUT file] [TIMEOUT seconds])
# Paths in ARGS and EXPECTED are relative to the source tree. STDOUT sends stdout to that file (e.g.
# /dev/full) instead of the test's output file; STDERR_NOT lists texts stderr must not contain;
# TIMEOUT kills the command after that many seconds (a failure: a hang).
function(hs_cli_test name)
  cmake_parse_arguments(T "" "EXIT;EXPECTED;REL;ABS;STDOUT;TIMEOUT" "ARGS;STDERR_HAS;STDERR_NOT" ${ARGN})
  string(REPLACE ";" "|" args "${T_ARGS}")
  set(out ${CMAKE_CURRENT_BINARY_DIR}/cli-out/${name}.out)
  if(DEFINED T_STDOUT)
    set(out ${T_STDOUT})
  endif()
  set(defs -DHSTOOL=$<TARGET_FILE:hs-tool> "-DARGS=${args}" -DWORKDIR=${PROJECT_SOURCE_DIR} -DOUT=${out})
  if(DEFINED T_STDERR_NOT)
    string(REPLACE ";" "|" nots "${T_STDERR_NOT}")
    list(APPEND defs "-DSTDERR_NOT=${nots}")
  endif()
  if(DEFINED T_EXIT)
    list(APPEND defs -DEXIT=${T_EXIT})
  endif()
  if(DEFINED T_EXPECTED)
    if(NOT DEFINED T_REL)
      set(T_REL 1e-6)
    endif()
    if(NOT DEFINED T_ABS)
      set(T_ABS 1e-9)
    endif()
    list(APPEND defs -DEXPECTED=${PROJECT_SOURCE_DIR}/${T_EXPECTED} -DCOMPARE=$<TARGET_FILE:hs-compare>
                     -DREL=${T_REL} -DABS=${T_ABS})
  endif()
  if(DEFINED T_STDERR_HAS)
    string(REPLACE ";" "|" errs "${T_STDERR_HAS}")
    list(APPEND defs "-DSTDERR_HAS=${errs}")
  endif()
  if(DEFINED T_TIMEOUT)
    list(APPEND defs -DTIMEOUT=${T_TIMEOUT})
  endif()
  add_test(NAME cli.${name} COMMAND ${CMAKE_COMMAND} ${defs} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli.cmake)
endfunction()
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/cli-out)

# hs_cli_same(NAME ARGS1 ... ARGS2 ...): both command lines must print the same bytes.
function(hs_cli_same name)
  cmake_parse_arguments(T "" "" "ARGS1;ARGS2" ${ARGN})
  string(REPLACE ";" "|" a1 "${T_ARGS1}")
  string(REPLACE ";" "|" a2 "${T_ARGS2}")
  add_test(NAME cli.${name} COMMAND ${CMAKE_COMMAND} -DHSTOOL=$<TARGET_FILE:hs-tool> "-DARGS1=${a1}" "-DARGS2=${a2}"
           -DWORKDIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_same.cmake)
endfunction()
# hs_cli_shards(NAME NSHARDS ARGS ...): the sweep's N slices concatenated equal the whole output.
function(hs_cli_shards name nshards)
  cmake_parse_arguments(T "" "" "ARGS" ${ARGN})
  string(REPLACE ";" "|" a "${T_ARGS}")
  add_test(NAME cli.${name} COMMAND ${CMAKE_COMMAND} -DHSTOOL=$<TARGET_FILE:hs-tool> "-DARGS=${a}" -DNSHARDS=${nshards}
           -DWORKDIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_shards.cmake)
endfunction()
set(CLI_OUT ${CMAKE_CURRENT_BINARY_DIR}/cli-out)
# hs_cli_script(NAME SCRIPT): a cmake -P script given HSTOOL, WORKDIR and SCRATCH (its own empty folder).
function(hs_cli_script name script)
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/cli-out/${name}.d)
  add_test(NAME cli.${name} COMMAND ${CMAKE_COMMAND} -DHSTOOL=$<TARGET_FILE:hs-tool> -DWORKDIR=${PROJECT_SOURCE_DIR}
           -DSCRATCH=${scratch} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/${script})
endfunction()

include(cli/cases.cmake)

# Every shipped robot loads and `info` runs on it; every shipped scenario validates.
file(GLOB shipped_robots RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/configs/robots/*.json)
foreach(r IN LISTS shipped_robots)
  get_filename_component(n ${r} NAME_WE)
  hs_cli_test(info.robot.${n} ARGS info --config ${r})
endforeach()
file(GLOB shipped_configs RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/configs/robots/*.json ${PROJECT_SOURCE_DIR}/configs/scenarios/*.json)
hs_cli_test(validate.shipped ARGS validate ${shipped_configs})

# Shipped configs against the JSON Schemas (Debian's python3-jsonschema).
find_program(HSTOOL_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(HSTOOL_SYSTEM_PYTHON)
  add_test(NAME schema.shipped_configs COMMAND ${HSTOOL_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/configs/schema/check.py
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()

# The worked studies in examples/ (issue 19): each runs with the built binary in QUICK mode into
# tests/example-out/<name> of the build tree, then tests/examples/check-<name>.sh checks its outputs
# against references the example does not use (closed forms, hand statics, a second count). They need
# bash and jq (scripts/setup.sh installs jq); python3 only checks that the SVGs are well-formed XML.
find_program(HSTOOL_BASH bash)
find_program(HSTOOL_JQ jq)
if(HSTOOL_BASH AND HSTOOL_JQ)
  foreach(ex fig7 cover-thickness passive-joint monte-carlo slurm-sweep assess-ur5)
    add_test(NAME example.${ex}
             COMMAND ${HSTOOL_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/examples/check-${ex}.sh $<TARGET_FILE:hs-tool>
                     ${CMAKE_CURRENT_BINARY_DIR}/example-out/${ex} ${PROJECT_SOURCE_DIR} "${HSTOOL_SYSTEM_PYTHON}")
    set_tests_properties(example.${ex} PROPERTIES TIMEOUT 120 LABELS example)
  endforeach()
else()
  message(STATUS "bash or jq not found: the example.* tests are not registered (scripts/setup.sh installs jq)")
endif()

# Fuzzing (issue 15): the targets in tests/fuzz/, replayed over tests/fuzz/regressions/ by every ctest
# run (in .ci/run's ASan build too); with HSTOOL_FUZZ=ON and clang, the libFuzzer binaries
# (scripts/fuzz.sh builds and runs them).
add_library(hstool_fuzz_targets STATIC fuzz/fuzz_targets.cpp)
target_link_libraries(hstool_fuzz_targets PUBLIC hstool)
target_compile_definitions(hstool_fuzz_targets PRIVATE HSTOOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(hstool_fuzz_targets PRIVATE ${HSTOOL_WARNINGS})
add_executable(hstool_fuzz_replay fuzz/fuzz_replay.cpp)
target_link_libraries(hstool_fuzz_replay PRIVATE hstool_fuzz_targets)
add_test(NAME fuzz.replay-regressions COMMAND hstool_fuzz_replay ${PROJECT_SOURCE_DIR}/tests/fuzz/regressions)
set_tests_properties(fuzz.replay-regressions PROPERTIES TIMEOUT 600)
if(HSTOOL_FUZZ)
  foreach(t config analyse csv)
    add_executable(hstool_fuzz_${t} fuzz/fuzz_${t}.cpp)
    target_link_libraries(hstool_fuzz_${t} PRIVATE hstool_fuzz_targets)
    target_link_options(hstool_fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

# The assess HTML report in a real browser (issue 19): headless Chromium renders it to the DOM and a
# PNG, checked not blank or broken (tests/report/). Skipped (exit 77) when no Chromium is installed;
# scripts/setup.sh installs chromium-headless-shell, so .ci/run runs it. (HSTOOL_BASH, HSTOOL_JQ: found
# above for the examples.)
if(HSTOOL_BASH AND HSTOOL_JQ AND HSTOOL_SYSTEM_PYTHON)
  add_test(NAME report.assess-chromium
           COMMAND ${HSTOOL_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/report/check-assess-report.sh $<TARGET_FILE:hs-tool>
                   ${CMAKE_CURRENT_BINARY_DIR}/report-out ${PROJECT_SOURCE_DIR} ${HSTOOL_SYSTEM_PYTHON})
  set_tests_properties(report.assess-chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS report)
endif()
