# The `colocate` command. Each top-level command lives in its own <name>_command.cpp and is
# listed in main.cpp's command table.
add_library(colocate_cli_args args.cpp)
target_include_directories(colocate_cli_args PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_cli_args PRIVATE colocate_warnings)

add_executable(colocate
  main.cpp
  tracker_command.cpp
  db_command.cpp
)
target_link_libraries(colocate PRIVATE colocate_cli_args colocate_io colocate_warnings)
target_link_libraries(colocate PRIVATE colocate_storage)
target_link_libraries(colocate PRIVATE colocate_calib_tracker colocate_io_tracker colocate_sim_tracker)
