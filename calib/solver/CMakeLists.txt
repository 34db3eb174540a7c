# Small pieces every least-squares stage shares (robust losses), on top of Ceres.
add_library(colocate_calib_solver noise_model.cpp robust_loss.cpp small_problem.cpp acceptance.cpp)
target_include_directories(colocate_calib_solver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_calib_solver PUBLIC Ceres::ceres PRIVATE colocate_warnings)
