# server/publish tests: results of the real calibrations on simulated devices (fixed seeds),
# stored in a real SQLite file and read back through storage's profile lookup.
colocate_add_test(state_messages_test state_messages_test.cpp calibrated_workbench.cpp)
target_link_libraries(state_messages_test PRIVATE colocate_server_publish colocate_storage
                      colocate_io_phantom colocate_io_registration colocate_io_tracker
                      colocate_sim_phantom colocate_sim_tracker colocate_sim_registration)
target_include_directories(state_messages_test PRIVATE ${PROJECT_SOURCE_DIR})
colocate_add_test(colocation_prediction_message_test colocation_prediction_message_test.cpp)
target_link_libraries(colocation_prediction_message_test PRIVATE colocate_server_publish
                      colocate_calib_visual colocate_calib_geometry)
colocate_add_test(viewing_geometry_test viewing_geometry_test.cpp)
target_link_libraries(viewing_geometry_test PRIVATE colocate_server_publish colocate_calib_visual)
