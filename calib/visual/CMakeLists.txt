# Paper section 5: analysis of visual distortion due to tracking and viewing errors.
add_library(colocate_calib_visual visual_distortion.cpp colocation.cpp colocation_prediction.cpp)
target_include_directories(colocate_calib_visual PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_calib_visual PUBLIC Eigen3::Eigen colocate_calib_geometry
                      PRIVATE colocate_warnings)
