# Tests mirror the source tree: tests/<dir>/<unit>_test.cpp. Benchmarks are in tests/bench.

# colocate_add_test(<name> <sources...>): a GoogleTest executable registered with ctest.
# Each test is labelled by the tree it tests (calib, idl, storage, clients, server, e2e), so a
# job can run a part: `ctest -L '^(calib|idl|storage)$'` (deploy/sanitize.sh).
function(colocate_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main colocate_warnings)
  file(RELATIVE_PATH tree ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
  string(REGEX REPLACE "/.*" "" tree "${tree}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${tree})
  # `ninja colocate_tests_<tree>` builds one tree's tests (and what they run) only.
  if(NOT TARGET colocate_tests_${tree})
    add_custom_target(colocate_tests_${tree})
  endif()
  add_dependencies(colocate_tests_${tree} ${name})
endfunction()

add_subdirectory(calib)
add_subdirectory(idl)
add_subdirectory(storage)
add_subdirectory(clients/cli)
add_subdirectory(clients/devices)
add_subdirectory(clients/acquire)
add_subdirectory(clients/io)
add_subdirectory(clients/lib)
add_subdirectory(clients/report)
add_subdirectory(server)
add_subdirectory(e2e)
add_subdirectory(deploy)
add_subdirectory(layering)
if(COLOCATE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(COLOCATE_FUZZ)
  add_subdirectory(fuzz)
endif()
