foreach(unit pivot_calibration touch_hotspot eye_calibration head_frame world_frame
        screen_registration registration_accuracy residual_tests uncertainty)
  colocate_add_test(${unit}_test ${unit}_test.cpp)
  target_link_libraries(${unit}_test PRIVATE colocate_calib_registration
                        colocate_sim_registration)
endforeach()
# The frames' acceptance, shared by the server and the offline commands (a target name of its
# own: tests/calib/phantom has an acceptance_test).
colocate_add_test(registration_acceptance_test acceptance_test.cpp)
target_link_libraries(registration_acceptance_test PRIVATE colocate_calib_registration
                      colocate_sim_registration)
# Issue 12, the chain: the calibrated PHANToM table's error in the screen registration's
# covariance.
colocate_add_test(chained_screen_uncertainty_test chained_screen_uncertainty_test.cpp)
target_link_libraries(chained_screen_uncertainty_test PRIVATE colocate_calib_registration
                      colocate_calib_phantom colocate_sim_workbench)
colocate_add_test(chained_world_uncertainty_test chained_world_uncertainty_test.cpp)
target_link_libraries(chained_world_uncertainty_test PRIVATE colocate_calib_registration
                      colocate_calib_phantom colocate_sim_workbench)
colocate_add_test(chained_pivot_uncertainty_test chained_pivot_uncertainty_test.cpp)
target_link_libraries(chained_pivot_uncertainty_test PRIVATE colocate_calib_registration
                      colocate_calib_tracker colocate_sim_workbench colocate_sim_raw_link)
