# The layer check: every #include of every library's files must name a header of
# the library itself or of one it depends on (its DEPS in CMakeLists.txt, followed
# through), so an arrow that goes up (control including the daemon, a pure library
# including Asio) fails the build. Run at build time by the target
# quadtrack_layer_check (cmake/layers.cmake), and by its test on seeded copies:
#   cmake -DROOT=<tree with include/ and src/> -DLAYERS=<build>/layers.cmake -P check_layers.cmake
# LAYERS (written at configure time) sets QUADTRACK_LAYER_NAMES and, for each
# name, QUADTRACK_LAYER_<name>_FOLDER and QUADTRACK_LAYER_<name>_ALLOWED (the
# library, its quadtrack libraries and external targets, all the way down).
# A file belongs to the library of the longest folder that holds it
# (include/quadtrack/<folder>/... or src/<folder>/...).
cmake_minimum_required(VERSION 3.18)
if(NOT ROOT OR NOT LAYERS)
  message(FATAL_ERROR "check_layers: ROOT and LAYERS are required")
endif()
include("${LAYERS}")

# An include's first path component -> the external target that provides it.
set(external_asio asio)
set(external_asio.hpp asio)
set(external_spdlog spdlog::spdlog)
set(external_nlohmann nlohmann_json::nlohmann_json)
set(external_pcap PkgConfig::PCAP)
set(external_pcap.h PkgConfig::PCAP)
set(external_systemd PkgConfig::SYSTEMD)
set(external_yaml-cpp yaml-cpp)
set(external_Eigen Eigen3::Eigen)

# The library whose folder holds `dir` (a path below include/quadtrack or src), or "".
function(owner_of dir out)
  set(best "")
  set(best_length 0)
  foreach(name IN LISTS QUADTRACK_LAYER_NAMES)
    set(folder "${QUADTRACK_LAYER_${name}_FOLDER}")
    string(LENGTH "${folder}" length)
    if((dir STREQUAL folder OR dir MATCHES "^${folder}/") AND length GREATER best_length)
      set(best "${name}")
      set(best_length ${length})
    endif()
  endforeach()
  set(${out} "${best}" PARENT_SCOPE)
endfunction()

file(GLOB_RECURSE files RELATIVE "${ROOT}" "${ROOT}/include/quadtrack/*" "${ROOT}/src/*")
list(SORT files)
set(problems "")
set(checked 0)
foreach(file IN LISTS files)
  if(NOT file MATCHES "\\.(hpp|cpp|h)$")
    continue()
  endif()
  string(REGEX REPLACE "^(include/quadtrack|src)/" "" below "${file}")
  get_filename_component(dir "${below}" DIRECTORY)
  owner_of("${dir}" owner)
  if(NOT owner)
    string(APPEND problems "  ${file}: in no library's folder (quadtrack_add_library in CMakeLists.txt)\n")
    continue()
  endif()
  math(EXPR checked "${checked} + 1")
  set(allowed ${QUADTRACK_LAYER_${owner}_ALLOWED})
  set(folder "${QUADTRACK_LAYER_${owner}_FOLDER}")
  file(STRINGS "${ROOT}/${file}" includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
  foreach(line IN LISTS includes)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]*)[>\"].*$" "\\1" header "${line}")
    if(header MATCHES "^quadtrack/(.*)$")
      get_filename_component(target_dir "${CMAKE_MATCH_1}" DIRECTORY)
      owner_of("${target_dir}" target)
      if(NOT target)
        string(APPEND problems "  ${file}: includes \"${header}\", which is in no library\n")
      elseif(NOT target IN_LIST allowed)
        string(APPEND problems "  ${file}: library '${folder}' includes \"${header}\" of layer "
                               "'${QUADTRACK_LAYER_${target}_FOLDER}', which it does not depend on\n")
      endif()
    else()
      string(REGEX REPLACE "/.*$" "" first "${header}")
      set(provider "${external_${first}}")
      if(provider AND NOT provider IN_LIST allowed)
        string(APPEND problems "  ${file}: library '${folder}' includes <${header}> of '${provider}', "
                               "which it does not depend on\n")
      endif()
    endif()
  endforeach()
endforeach()

if(problems)
  message(FATAL_ERROR "layer check: includes that go against the libraries' dependencies "
                      "(CMakeLists.txt, docs/architecture.md \"Layers\"):\n${problems}")
endif()
list(LENGTH QUADTRACK_LAYER_NAMES libraries)
message(STATUS "layer check: ${checked} files of ${libraries} libraries include only what they depend on")
