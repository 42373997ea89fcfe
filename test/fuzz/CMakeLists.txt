# Fuzz targets (docs/fuzzing.md): one file per target, each defining
# LLVMFuzzerTestOneInput, with the libraries it exercises.
#   normal build: quadtrack-fuzz-replay-<target> (replay_main.cpp) and the ctest
#                 entry fuzz-regress.<target>, which runs corpus/<target> and crashes/<target>;
#   QUADTRACK_FUZZ=ON (clang++): quadtrack-fuzz-<target>, the libFuzzer program (tools/fuzz).
# The one list of targets (tools/fuzz reads this line).
set(QUADTRACK_FUZZ_TARGETS navdata at-parser vrpn-datagram vrpn-stream pcap control-request config)
set(quadtrack_fuzz_deps_navdata quadtrack_ardrone)
set(quadtrack_fuzz_deps_at-parser quadtrack_ardrone)
set(quadtrack_fuzz_deps_vrpn-datagram quadtrack_mocap)
set(quadtrack_fuzz_deps_vrpn-stream quadtrack_mocap)
set(quadtrack_fuzz_deps_pcap quadtrack_inspect nlohmann_json::nlohmann_json)
set(quadtrack_fuzz_deps_control-request quadtrack_daemon_io nlohmann_json::nlohmann_json)
set(quadtrack_fuzz_deps_config quadtrack_daemon_app quadtrack_config quadtrack_sim_flight quadtrack_sim_drone
    quadtrack_sim_mocap quadtrack_sim_faults)

foreach(target ${QUADTRACK_FUZZ_TARGETS})
  string(REPLACE "-" "_" source "${target}")
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/${source}.cpp)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  set(crashes ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${target})

  add_executable(quadtrack-fuzz-replay-${target} replay_main.cpp ${source})
  target_link_libraries(quadtrack-fuzz-replay-${target} PRIVATE ${quadtrack_fuzz_deps_${target}})
  target_include_directories(quadtrack-fuzz-replay-${target} PRIVATE ${PROJECT_SOURCE_DIR}/test)
  # Every kept input: the corpus must exist and hold files; crashes/<target> where there is one.
  add_test(NAME fuzz-regress.${target}
           COMMAND quadtrack-fuzz-replay-${target} ${corpus} --optional ${crashes})
  set_tests_properties(fuzz-regress.${target} PROPERTIES TIMEOUT 300)

  if(QUADTRACK_FUZZ)
    add_executable(quadtrack-fuzz-${target} ${source})
    target_link_libraries(quadtrack-fuzz-${target} PRIVATE ${quadtrack_fuzz_deps_${target}})
    target_include_directories(quadtrack-fuzz-${target} PRIVATE ${PROJECT_SOURCE_DIR}/test)
    target_link_options(quadtrack-fuzz-${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
