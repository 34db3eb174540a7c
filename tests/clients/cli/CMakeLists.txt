# The `colocate` command as a user runs it: each test runs the real binary as a child process
# (COLOCATE_BINARY) on files in a temporary directory, and the service commands against a real
# colocate-server or none (--help, no-server errors).
foreach(unit phantom registration tracker)
  colocate_add_test(${unit}_cli_test ${unit}_cli_test.cpp)
  target_link_libraries(${unit}_cli_test PRIVATE colocate_io Eigen3::Eigen)
endforeach()

# The `colocate db` command (clients/cli/db_command.cpp) on real database files.
colocate_add_test(db_cli_test db_cli_test.cpp)
target_link_libraries(db_cli_test PRIVATE colocate_storage SQLite::SQLite3)
target_include_directories(db_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(db_cli_test colocate)
target_compile_definitions(db_cli_test PRIVATE COLOCATE_CLI="$<TARGET_FILE:colocate>")

colocate_add_test(demo_cli_test demo_cli_test.cpp)
colocate_add_test(hang_watchdog_test hang_watchdog_test.cpp)
target_include_directories(hang_watchdog_test PRIVATE ${PROJECT_SOURCE_DIR})
colocate_add_test(workbench_cli_test workbench_cli_test.cpp)
target_link_libraries(workbench_cli_test PRIVATE colocate_io Eigen3::Eigen)
target_link_libraries(demo_cli_test PRIVATE colocate_storage)
target_compile_definitions(demo_cli_test PRIVATE
  COLOCATE_PKI_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/pki.sh")

colocate_add_test(client_cli_test client_cli_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_link_libraries(client_cli_test PRIVATE colocate_client)

foreach(target phantom_cli_test registration_cli_test tracker_cli_test demo_cli_test
               client_cli_test workbench_cli_test)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE COLOCATE_BINARY="$<TARGET_FILE:colocate>")
  add_dependencies(${target} colocate)
endforeach()
