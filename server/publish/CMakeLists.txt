# server/publish/: the UserProfile and DeviceState messages the server publishes, built from
# stored results. The estimates are read back with idl/estimates' parsers (the forms the solvers
# store); no DDS entities and no SQL here.
add_library(colocate_server_publish
  colocation_prediction_message.cpp
  device_state_message.cpp
  estimate_parsing.cpp
  profile_message.cpp
  viewing_geometry.cpp
)
target_include_directories(colocate_server_publish PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_server_publish
  PUBLIC colocate_idl colocate_storage_types colocate_calib_visual
  PRIVATE colocate_wire colocate_estimates colocate_calib_geometry colocate_warnings)
