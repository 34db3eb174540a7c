# libFuzzer targets (clang, -DCOLOCATE_FUZZ=ON, usually with -DCOLOCATE_SANITIZE=ON): one per
# decoder of outside bytes. deploy/sanitize.sh runs each for a short bounded time; a longer run
# is `deploy/sanitize.sh --fuzz-only --fuzz-seconds 600`. Each target also has a ctest that
# replays its seed corpus once (label fuzz), so a target that no longer builds or crashes on
# its own seeds fails the sanitizer job.
function(colocate_add_fuzzer name)
  add_executable(${name} ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE colocate_warnings)
endfunction()

colocate_add_fuzzer(csv_readers_fuzz csv_readers_fuzz.cpp)
target_link_libraries(csv_readers_fuzz PRIVATE colocate_io_registration colocate_io_tracker)
colocate_add_fuzzer(estimate_parsers_fuzz estimate_parsers_fuzz.cpp)
target_link_libraries(estimate_parsers_fuzz PRIVATE colocate_estimates)
colocate_add_fuzzer(device_streams_fuzz device_streams_fuzz.cpp)
target_link_libraries(device_streams_fuzz PRIVATE colocate_devices_fastrak colocate_devices_phantom)
colocate_add_fuzzer(wire_messages_fuzz wire_messages_fuzz.cpp)
# The client's decoders (colocate_client) and the server's solve request check are in one target:
# tests/ are outside the layering rules, and each side's decoder is linked as it ships.
target_link_libraries(wire_messages_fuzz PRIVATE colocate_wire colocate_dds colocate_client
                      colocate_server_solve_request)

add_executable(wire_seeds wire_seeds.cpp)
target_link_libraries(wire_seeds PRIVATE colocate_dds colocate_warnings)
add_custom_target(colocate_fuzzers)
add_dependencies(colocate_fuzzers csv_readers_fuzz estimate_parsers_fuzz device_streams_fuzz
                 wire_messages_fuzz wire_seeds)

foreach(target csv_readers estimate_parsers device_streams)
  add_test(NAME fuzz_${target}_seeds
           COMMAND ${target}_fuzz -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  set_tests_properties(fuzz_${target}_seeds PROPERTIES LABELS fuzz)
endforeach()
add_test(NAME fuzz_wire_messages_seeds
         COMMAND sh -c "mkdir -p wire_corpus && ./wire_seeds wire_corpus && ./wire_messages_fuzz -runs=0 wire_corpus"
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(fuzz_wire_messages_seeds PROPERTIES LABELS fuzz)
