# Storage tests: real SQLite files in temporary directories, real child processes, no mocks.
foreach(unit hostile_strings results schema store)
  colocate_add_test(${unit}_test ${unit}_test.cpp)
  target_link_libraries(${unit}_test PRIVATE colocate_storage SQLite::SQLite3)
endforeach()
