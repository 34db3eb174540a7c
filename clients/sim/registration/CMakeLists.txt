# Simulated devices with known truth for hotspot, view and screen calibration.
add_library(colocate_sim_registration
  noise.cpp
  pivot_simulator.cpp
  screen_simulator.cpp
  touch_simulator.cpp
  view_simulator.cpp
)
target_include_directories(colocate_sim_registration PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_sim_registration PUBLIC colocate_calib_registration Eigen3::Eigen
                      PRIVATE colocate_warnings)
