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
# BoundedQueue (header-only): the request queues' bounds by count and by bytes.
colocate_add_test(server_bounded_queue_test bounded_queue_test.cpp)
target_include_directories(server_bounded_queue_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(server_bounded_queue_test PRIVATE Threads::Threads)
# Server processes driven by tests in this process:
#   at_most_once     requests committed before a SIGKILL are answered after the restart from
#                    their durable record, never run again;
#   startup_checks   a second server on one file, a corrupt file, a file it cannot write;
#   message_bounds   requests bounded by bytes before deserialisation; an oversized one dropped;
#   two_workbenches  two servers on one domain: only the named workbench's server answers.
foreach(unit at_most_once startup_checks message_bounds two_trackers two_workbenches)
  colocate_add_test(server_${unit}_test ${unit}_test.cpp
                    ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
  target_include_directories(server_${unit}_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(server_${unit}_test PRIVATE colocate_dds colocate_wire colocate_storage
                        colocate_sim_registration SQLite::SQLite3)
  add_dependencies(server_${unit}_test colocate-server)
  target_compile_definitions(server_${unit}_test PRIVATE
    COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")
endforeach()
# A server with DDS-Security: reply cache and at-most-once keyed by the authenticated identity,
# no file path in ServerStatus.
colocate_add_test(server_secured_server_test secured_server_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(server_secured_server_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(server_secured_server_test PRIVATE colocate_dds colocate_wire colocate_storage
                      colocate_sim_registration SQLite::SQLite3)
add_dependencies(server_secured_server_test colocate-server)
target_compile_definitions(server_secured_server_test PRIVATE
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>"
  COLOCATE_PKI_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/pki.sh")
# The server in this process (fault injection through ServerOptions::before_republish): a failed
# republication is retried without waiting for the next change.
colocate_add_test(server_republish_retry_test republish_retry_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(server_republish_retry_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(server_republish_retry_test PRIVATE colocate_server_core colocate_dds
                      colocate_wire colocate_storage colocate_sim_registration)
target_compile_definitions(server_republish_retry_test PRIVATE
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")  # for the support header (unused)
# A secured server in this process, facing participants whose announced certificate subject is
# not their certificate's: refused (STATUS_NOT_AUTHORIZED), nothing stored or audited.
colocate_add_test(server_unverified_requester_test unverified_requester_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(server_unverified_requester_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(server_unverified_requester_test PRIVATE colocate_server_core
                      colocate_sim_registration)
add_dependencies(server_unverified_requester_test colocate-server)
target_compile_definitions(server_unverified_requester_test PRIVATE
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>"
  COLOCATE_PKI_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/pki.sh")
# RecorderUsers (--recorder-users FILE): its format, errors and refusals.
colocate_add_test(server_recorder_users_test recorder_users_test.cpp)
target_include_directories(server_recorder_users_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(server_recorder_users_test PRIVATE colocate_server_core)
