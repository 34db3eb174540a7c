colocate_add_test(phantom_cli_test phantom_cli_test.cpp)
target_link_libraries(phantom_cli_test PRIVATE colocate_io)
target_compile_definitions(phantom_cli_test PRIVATE COLOCATE_BINARY="$<TARGET_FILE:colocate>")
add_dependencies(phantom_cli_test colocate)
