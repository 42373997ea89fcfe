# The libraries' layers, as quadtrack_add_library declared them (included after
# the last library). Writes ${PROJECT_BINARY_DIR}/layers.cmake: each library's
# folder and everything it may include (itself and its DEPS, followed through);
# stops the configuration when a library declared PURE reaches an I/O
# dependency; and adds the build step quadtrack_layer_check
# (cmake/check_layers.cmake), which every library waits for, so that an
# include that goes against the dependencies fails the build.

# What a PURE library may not depend on, even through another library.
set(QUADTRACK_IO_TARGETS asio spdlog::spdlog nlohmann_json::nlohmann_json PkgConfig::PCAP
    PkgConfig::SYSTEMD)

# The library's closure: itself, its DEPS and theirs (quadtrack libraries by
# their layer name, other targets as named).
function(quadtrack_layer_closure name out)
  set(closure ${name})
  set(queue ${name})
  while(queue)
    list(POP_FRONT queue current)
    get_property(deps GLOBAL PROPERTY QUADTRACK_LAYER_${current}_DEPS)
    foreach(dep IN LISTS deps)
      if(dep MATCHES "^quadtrack_(.*)$")
        set(dep "${CMAKE_MATCH_1}")
        if(NOT dep IN_LIST closure)
          list(APPEND queue ${dep})
        endif()
      endif()
      if(NOT dep IN_LIST closure)
        list(APPEND closure ${dep})
      endif()
    endforeach()
  endwhile()
  set(${out} ${closure} PARENT_SCOPE)
endfunction()

get_property(quadtrack_layers GLOBAL PROPERTY QUADTRACK_LAYERS)
set(layers_text "# Written by cmake/layers.cmake: the libraries and what each may include.\n")
string(APPEND layers_text "set(QUADTRACK_LAYER_NAMES ${quadtrack_layers})\n")
foreach(layer IN LISTS quadtrack_layers)
  get_property(folder GLOBAL PROPERTY QUADTRACK_LAYER_${layer}_FOLDER)
  get_property(pure GLOBAL PROPERTY QUADTRACK_LAYER_${layer}_PURE)
  quadtrack_layer_closure(${layer} closure)
  if(pure)
    foreach(io IN LISTS QUADTRACK_IO_TARGETS)
      if(io IN_LIST closure)
        message(FATAL_ERROR "quadtrack_${layer} is declared PURE but depends on ${io} "
                            "(its dependencies, followed through: ${closure})")
      endif()
    endforeach()
  endif()
  get_property(deps GLOBAL PROPERTY QUADTRACK_LAYER_${layer}_DEPS)
  if(pure)
    set(pure TRUE)
  else()
    set(pure FALSE)
  endif()
  string(APPEND layers_text "set(QUADTRACK_LAYER_${layer}_FOLDER ${folder})\n"
                            "set(QUADTRACK_LAYER_${layer}_DEPS ${deps})\n"
                            "set(QUADTRACK_LAYER_${layer}_PURE ${pure})\n"
                            "set(QUADTRACK_LAYER_${layer}_ALLOWED ${closure})\n")
endforeach()
file(CONFIGURE OUTPUT "${PROJECT_BINARY_DIR}/layers.cmake" CONTENT "${layers_text}")

file(GLOB_RECURSE quadtrack_layer_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/quadtrack/*
     ${PROJECT_SOURCE_DIR}/src/*)
add_custom_command(
  OUTPUT ${PROJECT_BINARY_DIR}/layer_check.stamp
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DLAYERS=${PROJECT_BINARY_DIR}/layers.cmake
          -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  COMMAND ${CMAKE_COMMAND} -E touch ${PROJECT_BINARY_DIR}/layer_check.stamp
  DEPENDS ${quadtrack_layer_files} ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
          ${PROJECT_BINARY_DIR}/layers.cmake
  COMMENT "Checking the includes against the libraries' layers"
  VERBATIM)
add_custom_target(quadtrack_layer_check ALL DEPENDS ${PROJECT_BINARY_DIR}/layer_check.stamp)
foreach(layer IN LISTS quadtrack_layers)
  get_target_property(type quadtrack_${layer} TYPE)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    add_dependencies(quadtrack_${layer} quadtrack_layer_check)
  endif()
endforeach()
