# The projector correction as applications apply it: Eigen only (the client library links it).
add_library(colocate_calib_projector_correction projector_correction.cpp)
target_include_directories(colocate_calib_projector_correction PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_calib_projector_correction PUBLIC Eigen3::Eigen
                      PRIVATE colocate_warnings)

# Hotspot, view, world and screen calibration (paper sections 4.1 and 4.4).
add_library(colocate_calib_registration
  eye_calibration.cpp
  head_frame.cpp
  least_squares_covariance.cpp
  pivot_calibration.cpp
  projector_linearization.cpp
  residual_tests.cpp
  acceptance.cpp
  screen_registration.cpp
  touch_hotspot.cpp
  world_frame.cpp
)
target_include_directories(colocate_calib_registration PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_calib_registration PUBLIC colocate_calib_geometry colocate_calib_solver
                      colocate_calib_projector_correction Eigen3::Eigen
                      PRIVATE Ceres::ceres colocate_warnings)
