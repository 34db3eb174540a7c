add_library(colocate_calib_phantom
  dhh_table.cpp
  forward_kinematics.cpp
  phantom_model.cpp
  observability.cpp
  grid_guidance.cpp
  grid_point_cost.cpp
  phantom_calibration.cpp
  validation.cpp
  acceptance.cpp
  base_pose.cpp
)
target_include_directories(colocate_calib_phantom PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_calib_phantom PUBLIC colocate_calib_geometry colocate_calib_solver Eigen3::Eigen
                      Ceres::ceres PRIVATE colocate_warnings)
