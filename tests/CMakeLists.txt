# Tests mirror the source tree: tests/<dir>/<unit>_test.cpp. Benchmarks are in tests/bench.

# colocate_add_test(<name> <sources...>): a GoogleTest executable registered with ctest.
# Each test is labelled by the tree it tests (calib, idl, storage, e2e, ...), in clients/ and
# server/ by the part (clients/io, server/core), so a job can run a part:
# `ctest -L '^(calib|idl|storage|clients/io)$'` (deploy/sanitize.sh), `-L '^server/'` a tree.
# colocate_add_test(name [RUN_SERIAL] sources...): RUN_SERIAL runs each of its tests with no
# other test beside it (for tests that pair two devices' streams by host time, which a loaded
# 2-core machine can put out of step).
function(colocate_add_test name)
  cmake_parse_arguments(arg "RUN_SERIAL" "" "" ${ARGN})
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE GTest::gtest_main colocate_warnings)
  file(RELATIVE_PATH path ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
  string(REGEX REPLACE "/.*" "" tree "${path}")
  # In the clients and server trees the label is the part ("clients/io", "server/core"), so a
  # job can take one part (the sanitizer job runs clients/io and clients/devices without
  # building the CLI and service suites) and `-L '^clients/'` the whole tree. One label each:
  # gtest_discover_tests passes a list of labels on as separate arguments.
  set(labels ${tree})
  string(REGEX MATCH "^(clients|server)/[^/]+" part "${path}")
  if(part)
    set(labels ${part})
    string(REPLACE "/" "_" part_target "${part}")
    if(NOT TARGET colocate_tests_${part_target})
      add_custom_target(colocate_tests_${part_target})
    endif()
    add_dependencies(colocate_tests_${part_target} ${name})
  endif()
  set(properties LABELS "${labels}")
  if(arg_RUN_SERIAL)
    list(APPEND properties RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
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
