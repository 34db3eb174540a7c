# Raw hotspot and view stages of one simulated workbench (tracker readings as reported, joint
# readings), with their truth.
add_library(colocate_sim_workbench raw_stage_sim.cpp workbench_sim.cpp)
target_include_directories(colocate_sim_workbench PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_sim_workbench PUBLIC colocate_sim_tracker colocate_sim_phantom
                      colocate_sim_raw_link colocate_sim_registration colocate_calib_phantom
                      PRIVATE colocate_warnings)

# Its files: one CSV per record kind in raw form, held-out readings, TRUTH.json.
add_library(colocate_sim_workbench_files workbench_files.cpp)
target_include_directories(colocate_sim_workbench_files PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_sim_workbench_files PUBLIC colocate_sim_workbench colocate_estimates
                      PRIVATE colocate_io colocate_io_phantom colocate_io_tracker
                      colocate_io_registration colocate_warnings)
