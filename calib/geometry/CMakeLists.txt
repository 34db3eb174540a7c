add_library(colocate_calib_geometry error_metrics.cpp rigid_fit.cpp rotation.cpp)
target_include_directories(colocate_calib_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_calib_geometry PUBLIC Eigen3::Eigen PRIVATE colocate_warnings)
