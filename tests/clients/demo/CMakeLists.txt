colocate_add_test(demo_cli_test demo_cli_test.cpp)
target_link_libraries(demo_cli_test PRIVATE colocate_storage)
target_compile_definitions(demo_cli_test PRIVATE COLOCATE_BINARY="$<TARGET_FILE:colocate>")
add_dependencies(demo_cli_test colocate)
