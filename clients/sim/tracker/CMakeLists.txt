# The simulated magnetic tracker with a rigid link to the PHANToM stylus (known truth).
add_library(colocate_sim_tracker tracker_sim.cpp)
target_include_directories(colocate_sim_tracker PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_sim_tracker PUBLIC colocate_calib_tracker colocate_calib_geometry
                      PRIVATE colocate_warnings)
