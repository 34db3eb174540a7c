# The simulated Fastrak on a pseudo-terminal (its thread holds the master side).
add_library(colocate_sim_fastrak fastrak_sim.cpp)
target_include_directories(colocate_sim_fastrak PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_sim_fastrak PUBLIC colocate_devices_fastrak colocate_sim_tracker
                      PRIVATE util colocate_warnings)
