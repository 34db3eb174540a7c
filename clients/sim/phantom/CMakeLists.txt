# The simulated PHANToM 3.0L and its grid calibration scene (known truth, seeded).
add_library(colocate_sim_phantom phantom_simulator.cpp grid_touch_sim.cpp)
target_include_directories(colocate_sim_phantom PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_sim_phantom PUBLIC colocate_calib_phantom PRIVATE colocate_warnings)

# The simulated arm streaming over the joint-stream protocol (pipe, loopback TCP, file).
add_library(colocate_sim_arm_stream joint_stream_sim.cpp)
target_include_directories(colocate_sim_arm_stream PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_sim_arm_stream PUBLIC colocate_calib_phantom
                      PRIVATE colocate_devices_phantom colocate_warnings)
