# Magnetic tracker calibration (paper section 4.3): registration of the tracker with the PHANToM
# through a rigid link, and the distortion correction table. The evaluator
# (correction_eval.hpp, correction_grid.hpp) is header-only and allocation-free.
add_library(colocate_calib_tracker
  acceptance.cpp
  correction_table.cpp
  hand_eye.cpp
  link_sample.cpp
  point_cells.cpp
  polynomial_correction.cpp
  range_error.cpp
  registration.cpp
  registration_report.cpp
  table_fill.cpp
  table_fit.cpp
  tracker_calibration.cpp
)
target_include_directories(colocate_calib_tracker PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_calib_tracker PUBLIC colocate_calib_geometry colocate_calib_solver Eigen3::Eigen
                      PRIVATE Ceres::ceres colocate_warnings)
