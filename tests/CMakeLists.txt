# Tests mirror the source tree: tests/<dir>/<unit>_test.cpp. Benchmarks are in tests/bench.

# colocate_add_test(<name> <sources...>): a GoogleTest executable registered with ctest.
function(colocate_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main colocate_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(calib)
add_subdirectory(idl)
add_subdirectory(storage)
add_subdirectory(clients/cli)
add_subdirectory(clients/io)
add_subdirectory(clients/lib)
add_subdirectory(clients/report)
add_subdirectory(server)
add_subdirectory(e2e)
add_subdirectory(layering)
if(COLOCATE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
