include(Catch)
add_library(quadtrack_test_main STATIC test_main.cpp support/allocation_counter.cpp support/process.cpp
  support/property.cpp support/sim_serve.cpp support/skip.cpp support/temp_dir.cpp
  support/test_names.cpp)
target_link_libraries(quadtrack_test_main PUBLIC Catch2::Catch2)
target_include_directories(quadtrack_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(quadtrack_test_main PUBLIC
  QUADTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  QUADTRACK_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  QUADTRACK_BINARY_DIR="${PROJECT_BINARY_DIR}")

# One test executable per folder: test/<path>/*.cpp -> quadtrack-test-<path with ->.
function(quadtrack_add_tests folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  string(REPLACE "/" "-" name "${folder}")
  add_executable(quadtrack-test-${name} ${sources})
  target_link_libraries(quadtrack-test-${name} PRIVATE quadtrack_test_main ${ARGN})
  # An entry that runs no test case, or a test case (leaf section) that checks
  # nothing, fails: test_main.cpp turns on Catch's -w NoTests -w NoAssertions
  # for every run (Catch 2.13 refuses options after the test name, where
  # EXTRA_ARGS would put them). A test that cannot run its check exits 77.
  catch_discover_tests(quadtrack-test-${name} TEST_PREFIX "${name}: "
    PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endfunction()

# The loader, and (the schema walk, data files) every program's validation of it.
quadtrack_add_tests(config quadtrack_config quadtrack_daemon_app quadtrack_sim_flight quadtrack_sim_drone
                    quadtrack_sim_mocap quadtrack_sim_faults)
if(TARGET quadtrack-test-config)  # test_config_programs runs the programs
  add_dependencies(quadtrack-test-config quadtrackd quadtrack-sim quadtrack-replay)
endif()
quadtrack_add_tests(model quadtrack_model quadtrack_plant)
quadtrack_add_tests(plant quadtrack_plant quadtrack_config quadtrack_sim_drone)
quadtrack_add_tests(control/nmpc quadtrack_control_nmpc quadtrack_plant)
quadtrack_add_tests(estimation quadtrack_estimation)
quadtrack_add_tests(control quadtrack_control quadtrack_sim_flight)
quadtrack_add_tests(control/follow quadtrack_control quadtrack_sim_flight)
quadtrack_add_tests(ardrone quadtrack_ardrone quadtrack_inspect)
quadtrack_add_tests(ardrone/session quadtrack_ardrone_session_io quadtrack_sim_drone)
quadtrack_add_tests(mocap quadtrack_mocap quadtrack_inspect PkgConfig::PCAP)
if(TARGET quadtrack-test-mocap AND TARGET quadtrack-inspect)
  add_dependencies(quadtrack-test-mocap quadtrack-inspect)  # test_inspect_json runs the program
endif()
quadtrack_add_tests(mocap/client quadtrack_mocap_client quadtrack_sim_mocap quadtrack_inspect)
quadtrack_add_tests(inspect quadtrack_inspect)
quadtrack_add_tests(daemon quadtrack_daemon_app quadtrack_sim_drone quadtrack_sim_flight quadtrack_sim_mocap)
quadtrack_add_tests(daemon/io quadtrack_daemon_io quadtrack_inspect quadtrack_mocap_client
                   quadtrack_sim_mocap quadtrack_ardrone)
if(TARGET quadtrack-test-daemon-io)  # runs quadtrackctl and quadtrack-inspect as processes
  add_dependencies(quadtrack-test-daemon-io quadtrackctl quadtrack-inspect)
endif()

# The config reference: config/default.yaml against what the programs read.
quadtrack_add_tests(docs quadtrack_daemon_app quadtrack_daemon_io quadtrack_sim_flight quadtrack_sim_drone
                    quadtrack_sim_mocap)

# The layer check of the build (cmake/check_layers.cmake) on this tree and on seeded copies.
quadtrack_add_tests(cmake)
if(TARGET quadtrack-test-cmake)
  target_compile_definitions(quadtrack-test-cmake PRIVATE QUADTRACK_CMAKE_COMMAND="${CMAKE_COMMAND}"
                             QUADTRACK_LAYERS_FILE="${PROJECT_BINARY_DIR}/layers.cmake")
endif()

# The simulator's fault injection (pure, virtual time) and the fake drone's faults.
quadtrack_add_tests(sim/faults quadtrack_sim_faults quadtrack_sim_drone)

# The simulator as a user runs it (needs the quadtrack-sim program).
quadtrack_add_tests(sim quadtrack_ardrone_session_io quadtrack_mocap_client)
if(TARGET quadtrack-test-sim)
  add_dependencies(quadtrack-test-sim quadtrack-sim)
endif()

# quadtrackd and quadtrack-sim serve as separate processes.
quadtrack_add_tests(daemon/integration quadtrack_mocap_client)
if(TARGET quadtrack-test-daemon-integration)
  add_dependencies(quadtrack-test-daemon-integration quadtrackd quadtrackctl quadtrack-sim
                   quadtrack-inspect)
endif()

# tools/quadtrack-tune (Python 3 with numpy): one ctest entry per case of test/tune/test_tune.py.
# Debian's python3 has numpy (tools/install-deps); a python3 earlier on PATH may not.
find_program(QUADTRACK_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT QUADTRACK_PYTHON3)
  find_program(QUADTRACK_PYTHON3 NAMES python3)
endif()
if(QUADTRACK_PYTHON3)
  execute_process(COMMAND ${QUADTRACK_PYTHON3} -c "import numpy" RESULT_VARIABLE numpy_missing
                  OUTPUT_QUIET ERROR_QUIET)
endif()
if(QUADTRACK_BUILD_INTEROP)
  include(interop/interop.cmake)  # node-ar-drone vs quadtrack-sim serve (a ctest entry; Python)
endif()
# tools/lib/quadtrack_process.py, the child processes of the Python tools and tests (bounded
# waits, every child reaped, no line lost), on small children of its own.
if(QUADTRACK_PYTHON3)
  add_test(NAME tools.quadtrack_process
           COMMAND ${QUADTRACK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_quadtrack_process.py
                   --lib ${PROJECT_SOURCE_DIR}/tools/lib --work ${CMAKE_CURRENT_BINARY_DIR}/tools)
  set_tests_properties(tools.quadtrack_process PROPERTIES TIMEOUT 120)
endif()
if(QUADTRACK_PYTHON3 AND NOT numpy_missing)
  foreach(case synthetic bad-input sim-kinematic sim-paper sim-tpc)
    add_test(NAME tune-${case}
             COMMAND ${QUADTRACK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/tune/test_tune.py ${case}
                     --tool ${PROJECT_SOURCE_DIR}/tools/quadtrack-tune
                     --sim $<TARGET_FILE:quadtrack-sim> --config-dir ${PROJECT_SOURCE_DIR}/config
                     --quadtrackd $<TARGET_FILE:quadtrackd>
                     --work ${CMAKE_CURRENT_BINARY_DIR}/tune/${case})
    set_tests_properties(tune-${case} PROPERTIES TIMEOUT 900)
  endforeach()
  # tools/quadtrack-identify: a drone simulated by the test itself, bad input, and the
  # identify mission flown by quadtrack-sim on paper plants with known mismatch.
  foreach(case synthetic bad-input sim-paper)
    add_test(NAME identify-${case}
             COMMAND ${QUADTRACK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/identify/test_identify.py ${case}
                     --tool ${PROJECT_SOURCE_DIR}/tools/quadtrack-identify
                     --sim $<TARGET_FILE:quadtrack-sim> --config-dir ${PROJECT_SOURCE_DIR}/config
                     --work ${CMAKE_CURRENT_BINARY_DIR}/identify/${case})
    set_tests_properties(identify-${case} PROPERTIES TIMEOUT 600)
  endforeach()
else()
  message(STATUS "quadtrack-tune and quadtrack-identify tests skipped: no python3 with numpy")
endif()

# tools/robustness on its CI subset (6 cells, a few seconds): config/square-robust.yaml
# against goal 1 of issue 19 (docs/controller.md, "Robustness"). Its safety part (no
# fault, |u| > 0.98 on under 2 % of ticks, no sustained swing) in every cell; the
# whole goal in the cells of velocity gain >= 1. At gain x0.5 the preset misses the
# precision part (RMS 0.138-0.155 m for 0.10): docs/controller.md says by how much.
if(QUADTRACK_PYTHON3)
  add_test(NAME robustness.ci-safety
           COMMAND ${QUADTRACK_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/robustness --cells ci
                   --preset square-robust --check-safety square-robust --jobs 1
                   --sim $<TARGET_FILE:quadtrack-sim>)
  add_test(NAME robustness.ci-goal1
           COMMAND ${QUADTRACK_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/robustness --cells ci
                   --min-gain 1 --preset square-robust --check-goal square-robust --jobs 1
                   --sim $<TARGET_FILE:quadtrack-sim>)
  set_tests_properties(robustness.ci-safety robustness.ci-goal1 PROPERTIES TIMEOUT 120)
endif()

# The Debian package: built from this tree by cpack, unpacked with dpkg -x, checked
# (files, control data, the installed quadtrackd on the installed config, the units).
add_test(NAME package.deb
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/package/check-deb.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/package ${PROJECT_VERSION})
set_tests_properties(package.deb PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# docs/config.md's key tables are generated from config/default.yaml: up to date?
if(QUADTRACK_PYTHON3)
  add_test(NAME docs.config-reference
           COMMAND ${QUADTRACK_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/config-reference --check)
endif()

# quadtrack-replay: the library against the daemon on a virtual clock, and the program.
quadtrack_add_tests(replay quadtrack_replay PkgConfig::PCAP)
if(TARGET quadtrack-test-replay)
  add_dependencies(quadtrack-test-replay quadtrack-replay)
endif()

# quadtrackd --record flying against quadtrack-sim serve, then quadtrack-replay (processes).
quadtrack_add_tests(replay/integration quadtrack_replay)
# The accelerated soak: 30 simulated minutes of the daemon on a virtual clock.
quadtrack_add_tests(soak quadtrack_replay)
if(TARGET quadtrack-test-replay-integration)
  add_dependencies(quadtrack-test-replay-integration quadtrackd quadtrack-sim quadtrack-replay)
endif()

# tools/plot_flight.py (Debian's python3 with matplotlib): one ctest entry per case.
if(QUADTRACK_PYTHON3)
  execute_process(COMMAND ${QUADTRACK_PYTHON3} -c "import matplotlib, numpy"
                  RESULT_VARIABLE matplotlib_missing OUTPUT_QUIET ERROR_QUIET)
endif()
if(QUADTRACK_PYTHON3 AND NOT matplotlib_missing)
  foreach(case sim-overlay daemon bad-csv)
    add_test(NAME plot-${case}
             COMMAND ${QUADTRACK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/plot/test_plot_flight.py ${case}
                     --tool ${PROJECT_SOURCE_DIR}/tools/plot_flight.py
                     --sim $<TARGET_FILE:quadtrack-sim> --daemon $<TARGET_FILE:quadtrackd>
                     --replay $<TARGET_FILE:quadtrack-replay>
                     --config-dir ${PROJECT_SOURCE_DIR}/config
                     --work ${CMAKE_CURRENT_BINARY_DIR}/plot/${case})
    set_tests_properties(plot-${case} PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
  endforeach()
else()
  message(STATUS "plot_flight tests skipped: no python3 with matplotlib")
endif()

# tools/scenarios: the closed-loop fault scenarios (quadtrackd against quadtrack-sim serve
# as processes), the CI subset (tools/scenarios --list marks it; --all runs the whole table
# by hand). Alone, so that the other tests do not load the real-time flights; four at a
# time after the clean reference (a flight is ~2 % of a core; 197 s one by one, 71 s so).
if(QUADTRACK_PYTHON3)
  add_test(NAME scenarios-ci
           COMMAND ${QUADTRACK_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/scenarios --jobs 4
                   --sim $<TARGET_FILE:quadtrack-sim> --daemon $<TARGET_FILE:quadtrackd>)
  set_tests_properties(scenarios-ci PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  # tools/soak scaled down: 75 s of quadtrackd against quadtrack-sim serve with
  # one land / take-off cycle, the same resource and flight-log checks. Not alone: what
  # it judges (RSS, threads, fds, ticks, flight-log rows) must hold on a loaded machine.
  add_test(NAME soak-short
           COMMAND ${QUADTRACK_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/soak --minutes 1.25
                   --cycle-minutes 0.6 --sample-s 2 --warmup-s 30
                   --sim $<TARGET_FILE:quadtrack-sim> --daemon $<TARGET_FILE:quadtrackd>
                   --ctl $<TARGET_FILE:quadtrackctl>)
  # COST: the longest entry starts first, so that it does not end the run alone.
  set_tests_properties(soak-short PROPERTIES TIMEOUT 300 COST 1000)
endif()

# Fuzz targets: the replay of their kept corpus and crashes (fuzz-regress.*), and with
# QUADTRACK_FUZZ=ON the libFuzzer programs (tools/fuzz, docs/fuzzing.md).
add_subdirectory(fuzz)
