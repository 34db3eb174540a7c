# server/core: the DDS service itself (ingest, solves, administration, state publication).
add_library(colocate_server_core
  admin_handler.cpp
  calibration_server.cpp
  ingest_handler.cpp
  instance_lock.cpp
  recorder_users.cpp
  solve_handler.cpp
  state_publisher.cpp
)
target_include_directories(colocate_server_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(colocate_server_core PRIVATE COLOCATE_VERSION="${PROJECT_VERSION}")
target_link_libraries(colocate_server_core
  PUBLIC colocate_dds colocate_wire colocate_server_solve colocate_server_solve_request colocate_storage colocate_calib_visual
         Threads::Threads
  PRIVATE colocate_server_publish colocate_warnings)
