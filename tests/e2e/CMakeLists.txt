# End to end: a real colocate-server and every client a separate `colocate` process.
colocate_add_test(e2e_service_cli_test service_cli_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(e2e_service_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(e2e_service_cli_test PRIVATE colocate_dds colocate_wire colocate_storage
                      colocate_sim_registration colocate_sim_raw_link colocate_io)
add_dependencies(e2e_service_cli_test colocate colocate-server)
target_compile_definitions(e2e_service_cli_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>"
  COLOCATE_VERSION="${PROJECT_VERSION}")

# The chain in raw form through separate processes, then `colocate apply` against the truth.
colocate_add_test(e2e_chain_cli_test chain_cli_test.cpp ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(e2e_chain_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(e2e_chain_cli_test PRIVATE colocate_dds colocate_wire colocate_storage
                      colocate_sim_raw_link colocate_sim_workbench colocate_io colocate_calib_geometry
                      colocate_calib_visual)
add_dependencies(e2e_chain_cli_test colocate colocate-server)
target_compile_definitions(e2e_chain_cli_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")

# The projector stage through separate processes: record, solve, chain, warp export.
colocate_add_test(e2e_projector_cli_test projector_cli_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(e2e_projector_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(e2e_projector_cli_test PRIVATE colocate_dds colocate_wire colocate_storage
                      colocate_sim_registration colocate_io colocate_io_registration
                      colocate_calib_geometry)
add_dependencies(e2e_projector_cli_test colocate colocate-server)
target_compile_definitions(e2e_projector_cli_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")

# The HTML report and `result get` on the demo's database, from the file and over DDS, and the
# report opened in headless Chromium (its screenshot kept in test-artifacts/).
colocate_add_test(e2e_report_cli_test report_cli_test.cpp ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(e2e_report_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(e2e_report_cli_test PRIVATE colocate_dds colocate_wire colocate_storage colocate_io
                      nlohmann_json::nlohmann_json)
add_dependencies(e2e_report_cli_test colocate colocate-server)
target_compile_definitions(e2e_report_cli_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>"
  COLOCATE_ARTIFACT_DIR="${CMAKE_BINARY_DIR}/test-artifacts")

# 10,000 users x 100 applications: the server starts, and a separate process gets any pair.
colocate_add_test(e2e_many_users_cli_test many_users_cli_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(e2e_many_users_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(e2e_many_users_cli_test PRIVATE colocate_dds colocate_wire colocate_storage
                      colocate_sim_registration colocate_io)
add_dependencies(e2e_many_users_cli_test colocate colocate-server)
target_compile_definitions(e2e_many_users_cli_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")

# DDS-Security end to end: a server and clients each with its own pki.sh identity.
colocate_add_test(e2e_security_cli_test security_cli_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(e2e_security_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(e2e_security_cli_test PRIVATE colocate_dds colocate_wire colocate_storage colocate_io
                      nlohmann_json::nlohmann_json)
add_dependencies(e2e_security_cli_test colocate colocate-server)
target_compile_definitions(e2e_security_cli_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>"
  COLOCATE_PKI_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/pki.sh")

# Recorders tied to users (--recorder-users): a secured server and clients, one identity each.
colocate_add_test(e2e_recorder_users_cli_test recorder_users_cli_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(e2e_recorder_users_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(e2e_recorder_users_cli_test PRIVATE colocate_dds colocate_wire colocate_storage
                      colocate_io nlohmann_json::nlohmann_json)
add_dependencies(e2e_recorder_users_cli_test colocate colocate-server)
target_compile_definitions(e2e_recorder_users_cli_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>"
  COLOCATE_PKI_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/pki.sh")

# `colocate acquire` from the simulated Fastrak on a pseudo-terminal, against a real server.
colocate_add_test(e2e_acquire_cli_test acquire_cli_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(e2e_acquire_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(e2e_acquire_cli_test PRIVATE colocate_dds colocate_wire colocate_storage
                      colocate_sim_fastrak colocate_calib_geometry nlohmann_json::nlohmann_json)
add_dependencies(e2e_acquire_cli_test colocate colocate-server)
target_compile_definitions(e2e_acquire_cli_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")

# `colocate acquire` under a pseudo-terminal: a sample on Enter (tracker and arm kinds), the live
# status line.
colocate_add_test(e2e_acquire_terminal_cli_test acquire_terminal_cli_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(e2e_acquire_terminal_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(e2e_acquire_terminal_cli_test PRIVATE colocate_dds colocate_wire
                      colocate_storage colocate_sim_fastrak colocate_sim_arm_stream
                      colocate_calib_geometry nlohmann_json::nlohmann_json util)
add_dependencies(e2e_acquire_terminal_cli_test colocate colocate-server)
target_compile_definitions(e2e_acquire_terminal_cli_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")

# `colocate acquire` of raw pivot readings corrected by the upstream tracker result.
colocate_add_test(e2e_acquire_chain_cli_test acquire_chain_cli_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(e2e_acquire_chain_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(e2e_acquire_chain_cli_test PRIVATE colocate_dds colocate_wire colocate_storage
                      colocate_sim_fastrak colocate_sim_raw_link colocate_sim_workbench colocate_io
                      colocate_sim_arm_stream
                      colocate_calib_geometry nlohmann_json::nlohmann_json)
add_dependencies(e2e_acquire_chain_cli_test colocate colocate-server)
target_compile_definitions(e2e_acquire_chain_cli_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")

# `colocate acquire --kind eye-alignment`: two Fastrak stations and the arm, the chain upstream.
# Run alone: the arm is paired with the head by arrival time, and a loaded machine once (in a
# clean-clone CI run beside a local suite) put a sample of a spoiled hold within the tolerance.
colocate_add_test(e2e_acquire_eye_cli_test RUN_SERIAL acquire_eye_cli_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(e2e_acquire_eye_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(e2e_acquire_eye_cli_test PRIVATE colocate_dds colocate_wire colocate_storage
                      colocate_sim_fastrak colocate_sim_raw_link colocate_sim_workbench colocate_io
                      colocate_sim_arm_stream
                      colocate_calib_geometry nlohmann_json::nlohmann_json)
add_dependencies(e2e_acquire_eye_cli_test colocate colocate-server)
target_compile_definitions(e2e_acquire_eye_cli_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")

# The issue's acceptance: the chain from the devices through `colocate acquire`, then the
# colocation error of fresh readings within the profile's predicted colocation error.
colocate_add_test(e2e_acquire_every_stage_cli_test acquire_every_stage_cli_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(e2e_acquire_every_stage_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(e2e_acquire_every_stage_cli_test PRIVATE colocate_dds colocate_wire
                      colocate_storage colocate_sim_fastrak colocate_sim_raw_link
                      colocate_sim_workbench colocate_io colocate_sim_arm_stream
                      colocate_calib_geometry colocate_calib_visual colocate_sim_phantom
                      colocate_estimates nlohmann_json::nlohmann_json)
add_dependencies(e2e_acquire_every_stage_cli_test colocate colocate-server)
target_compile_definitions(e2e_acquire_every_stage_cli_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")

# `colocate acquire` driven by the simulated arm alone (phantom-grid, screen, world) over loopback
# TCP and a FIFO, against a real server.
colocate_add_test(e2e_acquire_arm_cli_test acquire_arm_cli_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(e2e_acquire_arm_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(e2e_acquire_arm_cli_test PRIVATE colocate_dds colocate_wire colocate_storage
                      colocate_sim_arm_stream colocate_sim_phantom colocate_sim_workbench
                      colocate_estimates colocate_io colocate_calib_geometry
                      nlohmann_json::nlohmann_json)
add_dependencies(e2e_acquire_arm_cli_test colocate colocate-server)
target_compile_definitions(e2e_acquire_arm_cli_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")

# `colocate acquire --kind phantom-grid` following its guidance live, resumed, and the chain on.
colocate_add_test(e2e_acquire_grid_cli_test acquire_grid_cli_test.cpp
                  ${PROJECT_SOURCE_DIR}/tests/idl/dds/asan_options.cpp)
target_include_directories(e2e_acquire_grid_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(e2e_acquire_grid_cli_test PRIVATE colocate_dds colocate_wire colocate_storage
                      colocate_sim_arm_stream colocate_sim_phantom colocate_sim_workbench
                      colocate_estimates colocate_io colocate_calib_geometry
                      nlohmann_json::nlohmann_json)
add_dependencies(e2e_acquire_grid_cli_test colocate colocate-server)
target_compile_definitions(e2e_acquire_grid_cli_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>")
