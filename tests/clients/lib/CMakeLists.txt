# Client library tests: decoding and applying published state against calib/ on simulated
# values; subscriptions, Recorder, SolveClient and AdminClient against real DDS endpoints in
# this process (loopback, a domain and partition of each test's own); the service commands'
# --help and no-server errors; the installed package with a consumer project.
foreach(unit apply profile_subscription recorder solve_client)
  colocate_add_test(client_${unit}_test ${unit}_test.cpp
                    ${PROJECT_SOURCE_DIR}/tests/clients/dds/asan_options.cpp)
  target_link_libraries(client_${unit}_test PRIVATE colocate_client)
endforeach()
target_link_libraries(client_apply_test PRIVATE colocate_sim_phantom colocate_sim_tracker
                      colocate_sim_registration colocate_calib_registration)

colocate_add_test(client_cli_test client_cli_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/clients/dds/asan_options.cpp)
target_link_libraries(client_cli_test PRIVATE colocate_client)
target_compile_definitions(client_cli_test PRIVATE COLOCATE_BINARY="$<TARGET_FILE:colocate>")
add_dependencies(client_cli_test colocate)

# The installed package: install this build into a temporary prefix, then configure and build
# tests/install/consumer against it with find_package(Colocate), and run the consumer.
add_test(NAME client_install_consumer_test
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DCONSUMER_DIR=${PROJECT_SOURCE_DIR}/tests/install/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test
                 -DGENERATOR=${CMAKE_GENERATOR}
                 -P ${PROJECT_SOURCE_DIR}/tests/install/install_and_consume.cmake)
set_tests_properties(client_install_consumer_test PROPERTIES TIMEOUT 600)
