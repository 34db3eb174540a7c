foreach(unit pivot_calibration touch_hotspot eye_calibration head_frame world_frame
        screen_registration registration_accuracy residual_tests uncertainty)
  colocate_add_test(${unit}_test ${unit}_test.cpp)
  target_link_libraries(${unit}_test PRIVATE colocate_calib_registration
                        colocate_sim_registration)
endforeach()
