# The `colocate` command. Each top-level command lives in its own <name>_command.cpp and is
# listed in main.cpp's command table.
# Child processes (the demo's server and applications; the service benchmark's too).
add_library(colocate_child_process child_process.cpp)
target_include_directories(colocate_child_process PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_child_process PRIVATE colocate_warnings)
target_compile_definitions(colocate_child_process PRIVATE
  COLOCATE_SERVER_BUILD_PATH="$<TARGET_FILE:colocate-server>")

add_executable(colocate
  main.cpp
  db_command.cpp
  phantom_command.cpp
  phantom_report.cpp
  demo_acquire_stages.cpp
  demo_command.cpp
  demo_colocation_stage.cpp
  demo_phantom_stage.cpp
  demo_registration_stage.cpp
  demo_support.cpp
  demo_tracker_stage.cpp
  tracker_command.cpp
  hotspot_command.cpp
  view_command.cpp
  world_command.cpp
  screen_command.cpp
  projector_command.cpp
  state_command.cpp
  record_command.cpp
  acquire_command.cpp
  acquire_sources.cpp
  acquire_session.cpp
  acquire_stages.cpp
  acquire_eye_stage.cpp
  acquire_arm.cpp
  acquire_arm_options.cpp
  acquire_arm_stages.cpp
  acquire_live.cpp
  acquire_world_journal.cpp
  record_samples.cpp
  apply_command.cpp
  workbench_command.cpp
  service_options.cpp
  solve_command.cpp
  profile_command.cpp
  admin_command.cpp
  chain_command.cpp
  report_command.cpp
  stored_results_db.cpp
  stored_results_dds.cpp
)
target_link_libraries(colocate PRIVATE colocate_cli_args colocate_io colocate_warnings)
target_compile_definitions(colocate PRIVATE COLOCATE_VERSION="${PROJECT_VERSION}")
target_link_libraries(colocate PRIVATE colocate_calib_tracker colocate_io_tracker colocate_sim_tracker
                      colocate_sim_tracker_files)
target_link_libraries(colocate PRIVATE colocate_io_phantom colocate_sim_phantom)
target_link_libraries(colocate PRIVATE colocate_calib_registration colocate_calib_visual
                      colocate_io_registration colocate_sim_registration)
target_link_libraries(colocate PRIVATE colocate_storage)
target_link_libraries(colocate PRIVATE colocate_sim_workbench_files colocate_report)
# The demo runs colocate-server (and itself, as the application processes): installed they
# are siblings in bin/; in the build tree the server is found by its build path.
target_link_libraries(colocate PRIVATE colocate_client colocate_wire colocate_child_process)
add_dependencies(colocate colocate-server)
# The DDS service's client commands (record, solve, profile, history, activate, rollback).
target_link_libraries(colocate PRIVATE colocate_client colocate_wire colocate_storage_types)
# `colocate acquire`: the devices (Fastrak over a serial line) and the stillness logic.
target_link_libraries(colocate PRIVATE colocate_devices_fastrak colocate_devices_phantom colocate_acquire
                      colocate_sim_fastrak colocate_sim_arm_stream)
include(GNUInstallDirs)
install(TARGETS colocate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
