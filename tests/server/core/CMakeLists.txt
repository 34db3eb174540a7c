# The server as a real process (colocate-server) driven over DDS from the test process.
colocate_add_test(server_calibration_server_test calibration_server_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(server_calibration_server_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(server_calibration_server_test PRIVATE colocate_dds colocate_wire
                      colocate_server_publish colocate_storage colocate_sim_registration
                      colocate_sim_tracker)
add_dependencies(server_calibration_server_test colocate-server)
target_compile_definitions(server_calibration_server_test PRIVATE
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")
# ReplyCache (header-only): at-most-once replies, its bound and its thread safety.
colocate_add_test(server_reply_cache_test reply_cache_test.cpp)
target_include_directories(server_reply_cache_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(server_reply_cache_test PRIVATE Threads::Threads)
# At-most-once across a crash: requests committed before a SIGKILL are answered after the restart
# from their durable record, never run again.
colocate_add_test(server_at_most_once_test at_most_once_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(server_at_most_once_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(server_at_most_once_test PRIVATE colocate_dds colocate_wire colocate_storage
                      colocate_sim_registration)
add_dependencies(server_at_most_once_test colocate-server)
target_compile_definitions(server_at_most_once_test PRIVATE
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")
# Start-up refusals: a second server on one file, a corrupt file, a file it cannot write.
colocate_add_test(server_startup_checks_test startup_checks_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(server_startup_checks_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(server_startup_checks_test PRIVATE colocate_dds colocate_wire colocate_storage
                      colocate_sim_registration SQLite::SQLite3)
add_dependencies(server_startup_checks_test colocate-server)
target_compile_definitions(server_startup_checks_test PRIVATE
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")
# Requests bounded by bytes before deserialisation; an oversized one is dropped, the server serves on.
colocate_add_test(server_message_bounds_test message_bounds_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(server_message_bounds_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(server_message_bounds_test PRIVATE colocate_dds colocate_wire colocate_storage
                      colocate_sim_registration)
add_dependencies(server_message_bounds_test colocate-server)
target_compile_definitions(server_message_bounds_test PRIVATE
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")
