# Benchmarks (Google Benchmark). They are built with everything else but are not ctest tests:
# speed is measured here, never asserted in tests. Run e.g. build/tests/bench/<name>.
find_package(benchmark REQUIRED)

# colocate_add_benchmark(<name> <sources...>)
function(colocate_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE benchmark::benchmark colocate_warnings)
endfunction()

colocate_add_benchmark(phantom_bench phantom_bench.cpp)
target_link_libraries(phantom_bench PRIVATE colocate_calib_phantom colocate_sim_phantom)

colocate_add_benchmark(storage_bench storage_bench.cpp)
target_link_libraries(storage_bench PRIVATE colocate_storage)

colocate_add_benchmark(registration_bench registration_bench.cpp)
target_link_libraries(registration_bench PRIVATE colocate_calib_registration colocate_calib_visual
                      colocate_sim_registration)

colocate_add_benchmark(tracker_bench tracker_bench.cpp)
target_link_libraries(tracker_bench PRIVATE colocate_calib_tracker colocate_sim_tracker)

colocate_add_benchmark(dds_bench dds_bench.cpp)
target_link_libraries(dds_bench PRIVATE colocate_dds)

# The service end to end (a real colocate-server child process) against a bare ping-pong.
add_executable(service_bench service_bench.cpp)
target_link_libraries(service_bench PRIVATE colocate_client colocate_wire colocate_storage
                      colocate_sim_registration colocate_child_process colocate_warnings)
add_dependencies(service_bench colocate-server colocate)
target_compile_definitions(service_bench PRIVATE
  COLOCATE_SERVER_BUILD_PATH="$<TARGET_FILE:colocate-server>"
  COLOCATE_CLI_BUILD_PATH="$<TARGET_FILE:colocate>")

# The server's solves (SQLite read, conversions, stored JSON) against the bare calib/ calls.
colocate_add_benchmark(solve_bench solve_bench.cpp)
target_link_libraries(solve_bench PRIVATE colocate_server_solve colocate_storage
                      colocate_calib_phantom colocate_calib_tracker colocate_calib_registration
                      colocate_sim_phantom colocate_sim_tracker colocate_sim_registration
                      colocate_io_phantom)

# Receiver-side checks (idl/wire) and published-state conversions (server/publish) against
# the bare CDR step of the same messages.
colocate_add_benchmark(wire_bench wire_bench.cpp)
target_link_libraries(wire_bench PRIVATE colocate_wire colocate_server_publish colocate_io_tracker
                      colocate_sim_tracker colocate_storage)
target_include_directories(wire_bench PRIVATE ${PROJECT_SOURCE_DIR})

# The profile publication's history replacement against writing only the changed key.
colocate_add_benchmark(state_history_bench state_history_bench.cpp)
target_link_libraries(state_history_bench PRIVATE colocate_dds)

# DDS-Security's cost: solve round trip and durable ingest with and without, in one run.
add_executable(security_bench security_bench.cpp)
target_link_libraries(security_bench PRIVATE colocate_client colocate_wire colocate_storage
                      colocate_sim_registration colocate_child_process colocate_warnings)
add_dependencies(security_bench colocate-server)
target_compile_definitions(security_bench PRIVATE
  COLOCATE_SERVER_BUILD_PATH="$<TARGET_FILE:colocate-server>"
  COLOCATE_PKI_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/pki.sh")
