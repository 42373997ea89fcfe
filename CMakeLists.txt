cmake_minimum_required(VERSION 3.18)
# The one version: quadtrackd --version and the Debian package both take it from here.
project(quadtrack VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "NMPC + target position control flight controller for the Parrot AR.Drone 2.0")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Portable by default: a -march=native binary built on one machine can die with
# SIGILL on another (the flight laptop). quadtrack-bench prints which was used.
option(QUADTRACK_NATIVE "Tune for this machine's CPU (-march=native); not portable" OFF)
# What not every user needs. All on in a developer's build (tools/check runs them).
option(QUADTRACK_BUILD_TESTS "Build the tests (ctest)" ON)
option(QUADTRACK_BUILD_BENCH "Build quadtrack-bench" ON)
option(QUADTRACK_BUILD_INTEROP "ctest entry: node-ar-drone against quadtrack-sim serve" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(QUADTRACK_NATIVE)
  add_compile_options(-march=native)
endif()
# ASan+UBSan or TSan on every target (QUADTRACK_SANITIZE; tools/check --sanitize).
include(cmake/sanitize.cmake)
# libFuzzer instrumentation for every target (QUADTRACK_FUZZ, clang++ only): test/fuzz.
include(cmake/fuzz.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
if(QUADTRACK_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
endif()
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
find_package(nlohmann_json REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
add_library(asio INTERFACE)
target_include_directories(asio SYSTEM INTERFACE ${ASIO_INCLUDE_DIR})
target_compile_definitions(asio INTERFACE ASIO_STANDALONE ASIO_NO_DEPRECATED)
target_link_libraries(asio INTERFACE Threads::Threads)

# Build flags are reported by quadtrack-bench.
string(TOUPPER "${CMAKE_BUILD_TYPE}" QUADTRACK_BUILD_TYPE_UPPER)
get_directory_property(QUADTRACK_COMPILE_OPTIONS COMPILE_OPTIONS)
string(REPLACE ";" " " QUADTRACK_COMPILE_OPTIONS "${QUADTRACK_COMPILE_OPTIONS}")
set(QUADTRACK_BUILD_FLAGS
    "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE}: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${QUADTRACK_BUILD_TYPE_UPPER}} ${QUADTRACK_COMPILE_OPTIONS} (QUADTRACK_NATIVE=${QUADTRACK_NATIVE})")

# One static library per source folder: src/<path>/*.cpp -> quadtrack_<path with _>.
# Headers live in include/quadtrack/<module>/. Sub-folders (control/nmpc) are
# libraries of their own so that each part builds and tests on its own.
# DEPS are the layers below it: a file of the library may include only headers
# of the library and of its DEPS, followed through (cmake/layers.cmake checks
# it at build time). PURE: no I/O library (Asio, spdlog, ...) below it either.
function(quadtrack_add_library folder)
  cmake_parse_arguments(ARG "PURE" "" "DEPS" ${ARGN})
  string(REPLACE "/" "_" name "${folder}")
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${folder}/*.cpp)
  if(sources)
    add_library(quadtrack_${name} STATIC ${sources})
    target_include_directories(quadtrack_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(quadtrack_${name} PUBLIC ${ARG_DEPS})
  else()  # header-only (or not written yet)
    add_library(quadtrack_${name} INTERFACE)
    target_include_directories(quadtrack_${name} INTERFACE ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(quadtrack_${name} INTERFACE ${ARG_DEPS})
  endif()
  add_library(quadtrack::${name} ALIAS quadtrack_${name})  # e.g. quadtrack::control_nmpc
  set_property(GLOBAL APPEND PROPERTY QUADTRACK_LAYERS ${name})
  set_property(GLOBAL PROPERTY QUADTRACK_LAYER_${name}_FOLDER ${folder})
  set_property(GLOBAL PROPERTY QUADTRACK_LAYER_${name}_DEPS ${ARG_DEPS})
  set_property(GLOBAL PROPERTY QUADTRACK_LAYER_${name}_PURE ${ARG_PURE})
endfunction()

# The bottom layer: the clock, latest-value slots, the datagram tap (header-only).
quadtrack_add_library(common PURE)
quadtrack_add_library(config PURE DEPS quadtrack_common yaml-cpp)
quadtrack_add_library(model PURE DEPS Eigen3::Eigen quadtrack_config)
quadtrack_add_library(plant PURE DEPS quadtrack_model)
quadtrack_add_library(control/nmpc PURE DEPS quadtrack_model)
quadtrack_add_library(estimation PURE DEPS quadtrack_model)
# What every mission is: the reference w(t) and its samples (header-only).
quadtrack_add_library(control/reference PURE DEPS Eigen3::Eigen)
quadtrack_add_library(control/follow PURE DEPS quadtrack_control_reference quadtrack_estimation
                      quadtrack_config)
quadtrack_add_library(control PURE DEPS quadtrack_control_reference quadtrack_control_nmpc
                      quadtrack_control_follow quadtrack_estimation)
quadtrack_add_library(ardrone PURE DEPS quadtrack_model)
# The link to one drone: SessionCore (pure, on explicit time) and, in io/, Session over UDP.
quadtrack_add_library(ardrone/session PURE DEPS quadtrack_ardrone quadtrack_config)
quadtrack_add_library(ardrone/session/io DEPS quadtrack_ardrone_session asio spdlog::spdlog)
quadtrack_add_library(mocap PURE DEPS quadtrack_model)
quadtrack_add_library(mocap/client DEPS quadtrack_mocap asio spdlog::spdlog)
# The simulator's fault injection (sim.faults), shared by the fake drone, the VRPN server
# and the target path.
quadtrack_add_library(sim/faults DEPS quadtrack_config asio)
quadtrack_add_library(sim/flight DEPS quadtrack_control quadtrack_plant quadtrack_sim_faults)
quadtrack_add_library(sim/drone DEPS quadtrack_ardrone quadtrack_plant quadtrack_sim_faults asio
                      spdlog::spdlog)
quadtrack_add_library(sim/mocap DEPS quadtrack_mocap quadtrack_sim_faults asio spdlog::spdlog)
# The daemon's pure core (supervisor, adapters, flight loop, frame checks, mocap watch): no Asio.
quadtrack_add_library(daemon PURE DEPS quadtrack_control quadtrack_ardrone_session quadtrack_mocap
                      quadtrack_config)
quadtrack_add_library(inspect DEPS quadtrack_ardrone quadtrack_mocap PkgConfig::PCAP)
# quadtrackd's I/O parts: control socket and protocol, status, flight log, pcap, telemetry...
quadtrack_add_library(daemon/io DEPS quadtrack_control asio spdlog::spdlog nlohmann_json::nlohmann_json
                      PkgConfig::PCAP PkgConfig::SYSTEMD)
# quadtrackd itself: DaemonSettings and the Daemon (its threads, the core over the sockets).
quadtrack_add_library(daemon/app DEPS quadtrack_daemon quadtrack_daemon_io quadtrack_ardrone_session_io
                      quadtrack_mocap_client quadtrack_config spdlog::spdlog)
# quadtrack-replay's library: a capture through the daemon's flight loop; and
# the daemon on a virtual clock (virtual_flight) for its tests and benchmark.
quadtrack_add_library(replay DEPS quadtrack_daemon_app quadtrack_inspect quadtrack_sim_drone
                      quadtrack_sim_mocap asio)

# The layers: what each library may include, checked at build time.
include(cmake/layers.cmake)

# Programs: each folder in tools/ with C++ sources is one executable.
function(quadtrack_add_tool name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN})
endfunction()

quadtrack_add_tool(quadtrack-sim sim quadtrack_sim_flight quadtrack_sim_drone quadtrack_sim_mocap
                   spdlog::spdlog)
quadtrack_add_tool(quadtrack-inspect inspect quadtrack_inspect)
quadtrack_add_tool(quadtrack-replay replay quadtrack_replay nlohmann_json::nlohmann_json)
quadtrack_add_tool(quadtrackctl quadtrackctl quadtrack_daemon_io)
# quadtrackd, with the version `git describe` gives at build time.
add_custom_target(quadtrack_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DPROJECT_VERSION=${PROJECT_VERSION}
          -DOUT=${PROJECT_BINARY_DIR}/generated/quadtrack_version.hpp -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/quadtrack_version.hpp)
quadtrack_add_tool(quadtrackd quadtrackd quadtrack_daemon_app spdlog::spdlog)
if(TARGET quadtrackd)
  add_dependencies(quadtrackd quadtrack_version)
  target_include_directories(quadtrackd PRIVATE ${PROJECT_BINARY_DIR}/generated)
endif()
if(QUADTRACK_BUILD_BENCH)
  quadtrack_add_tool(quadtrack-bench bench quadtrack_control quadtrack_plant quadtrack_mocap
                     quadtrack_ardrone quadtrack_replay)
  # Registration objects in bench files must not be dropped by the linker: they are
  # in the executable itself, not in a library, so nothing more is needed.
  if(TARGET quadtrack-bench)
    target_compile_definitions(quadtrack-bench PRIVATE QUADTRACK_BUILD_FLAGS="${QUADTRACK_BUILD_FLAGS}")
  endif()
endif()

# cmake --install and the Debian package (cmake --build build --target package).
include(cmake/install.cmake)
include(cmake/package.cmake)

if(QUADTRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()
