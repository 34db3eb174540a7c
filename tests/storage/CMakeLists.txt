# Storage tests: real SQLite files in temporary directories, real child processes, no mocks.
foreach(unit hostile_strings maintenance request_log results schema store)
  colocate_add_test(${unit}_test ${unit}_test.cpp)
  target_link_libraries(${unit}_test PRIVATE colocate_storage SQLite::SQLite3)
endforeach()

# The crash test forks and SIGKILLs this helper, which ingests and acknowledges on stdout.
add_executable(ingest_child ingest_child.cpp)
target_link_libraries(ingest_child PRIVATE colocate_storage colocate_warnings)
colocate_add_test(crash_test crash_test.cpp)
target_link_libraries(crash_test PRIVATE colocate_storage)
add_dependencies(crash_test ingest_child)
target_compile_definitions(crash_test PRIVATE COLOCATE_INGEST_CHILD="$<TARGET_FILE:ingest_child>")

# Power loss: a VFS that drops every write not yet synced when the power goes.
colocate_add_test(power_loss_test power_loss_test.cpp power_loss_vfs.cpp)
target_link_libraries(power_loss_test PRIVATE colocate_storage SQLite::SQLite3)
target_include_directories(power_loss_test PRIVATE ${PROJECT_SOURCE_DIR})
