colocate_add_test(registration_files_test registration_files_test.cpp)
target_link_libraries(registration_files_test PRIVATE colocate_io_registration)

colocate_add_test(registration_cli_test registration_cli_test.cpp)
target_link_libraries(registration_cli_test PRIVATE colocate_io)
target_compile_definitions(registration_cli_test PRIVATE
                           COLOCATE_BINARY="$<TARGET_FILE:colocate>")
add_dependencies(registration_cli_test colocate)
