# Interop with a third-party client: node-ar-drone 0.3.3 flies `quadtrack-sim serve`
# on 127.0.0.1 (ephemeral ports). Skipped (exit 77) when node or node_modules is
# missing; under CI=true that is a failure instead.
if(TARGET quadtrack-sim AND QUADTRACK_PYTHON3)
  add_test(NAME interop.node-ar-drone
           COMMAND ${QUADTRACK_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/interop.py
                   $<TARGET_FILE:quadtrack-sim> ${PROJECT_SOURCE_DIR}/config/sim.yaml)
  set_tests_properties(interop.node-ar-drone PROPERTIES
                       SKIP_RETURN_CODE 77 TIMEOUT 90)
endif()
