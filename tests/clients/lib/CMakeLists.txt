# Client library tests: decoding and applying published state against calib/ on simulated
# values; subscriptions, Recorder, SolveClient and AdminClient against real DDS endpoints in
# this process (loopback, a domain and partition of each test's own); the installed package with
# a consumer project. The service commands' process tests are in tests/clients/cli.
foreach(unit apply profile_composition profile_subscription recorder secured_subscription
             solve_client)
  colocate_add_test(client_${unit}_test ${unit}_test.cpp
                    ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
  target_link_libraries(client_${unit}_test PRIVATE colocate_client)
endforeach()
target_compile_definitions(client_secured_subscription_test PRIVATE
                           COLOCATE_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy")
target_link_libraries(client_secured_subscription_test PRIVATE OpenSSL::Crypto)
target_link_libraries(client_apply_test PRIVATE colocate_sim_phantom colocate_sim_tracker
                      colocate_sim_registration colocate_calib_registration)
# The projector's correction as an application draws through it.
colocate_add_test(client_projector_apply_test projector_apply_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_link_libraries(client_projector_apply_test PRIVATE colocate_client colocate_sim_registration
                      colocate_calib_registration)

set(colocate_consumer_flags "")
if(COLOCATE_SANITIZE)
  set(colocate_consumer_flags "-fsanitize=address,undefined -DEIGEN_MALLOC_ALREADY_ALIGNED=1")
endif()
# The installed package: install this build into a temporary prefix, then configure and build
# tests/install/consumer against it with find_package(Colocate), and run the consumer.
add_test(NAME client_install_consumer_test
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DCONSUMER_DIR=${PROJECT_SOURCE_DIR}/tests/install/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test
                 -DGENERATOR=${CMAKE_GENERATOR}
                 "-DCONSUMER_FLAGS=${colocate_consumer_flags}"
                 -P ${PROJECT_SOURCE_DIR}/tests/install/install_and_consume.cmake)
set_tests_properties(client_install_consumer_test PROPERTIES TIMEOUT 600)
if(COLOCATE_SANITIZE)
  # The installed library is instrumented: the consumer must be too, and Fast DDS's own
  # new-delete-type-mismatch is silenced as in the DDS tests (asan_options.cpp).
  set_tests_properties(client_install_consumer_test PROPERTIES
                       ENVIRONMENT "ASAN_OPTIONS=new_delete_type_mismatch=0")
endif()
