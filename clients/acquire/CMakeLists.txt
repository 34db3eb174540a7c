# The guided acquisition's logic (`colocate acquire`): stillness judged on the record stream,
# stage coverage (with the solves' own measures from calib/).
add_library(colocate_acquire stillness.cpp)
target_include_directories(colocate_acquire PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_acquire PUBLIC Eigen3::Eigen
                      PRIVATE colocate_calib_registration colocate_warnings)
