# clients/report/: the HTML calibration report (inline SVG plots). Pure rendering from stored
# results: no DDS, no SQLite, no files.
add_library(colocate_report
  svg_plot.cpp
  report_html.cpp
  report_chain.cpp
  report_phantom.cpp
  report_tracker.cpp
  report_registration.cpp
  report_visual.cpp
)
target_include_directories(colocate_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_report
  PUBLIC colocate_storage_types
  PRIVATE colocate_estimates colocate_calib_phantom colocate_calib_projector_correction
          colocate_calib_visual Eigen3::Eigen colocate_warnings)
