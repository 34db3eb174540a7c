colocate_add_test(pivot_calibration_test pivot_calibration_test.cpp)
target_link_libraries(pivot_calibration_test PRIVATE colocate_calib_registration
                      colocate_sim_registration)
colocate_add_test(registration_accuracy_test registration_accuracy_test.cpp)
target_link_libraries(registration_accuracy_test PRIVATE colocate_calib_registration
                      colocate_sim_registration)
