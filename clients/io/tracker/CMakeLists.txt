# File formats of the tracker calibration: LINK.csv, RAW.csv, CORRECTED.csv, TRACKER.json and
# the simulator's TRUTH.json.
add_library(colocate_io_tracker tracker_files.cpp)
target_include_directories(colocate_io_tracker PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_io_tracker PUBLIC colocate_io colocate_calib_tracker
                      colocate_sim_tracker PRIVATE colocate_warnings)
