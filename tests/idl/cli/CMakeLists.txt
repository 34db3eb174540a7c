# idl/cli tests: the command-line parser both programs use.
colocate_add_test(args_test args_test.cpp)
target_link_libraries(args_test PRIVATE colocate_cli_args)
