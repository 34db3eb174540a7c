# The calibration report: its SVG writer and its selection on stored forms.
colocate_add_test(report_svg_plot_test svg_plot_test.cpp)
target_link_libraries(report_svg_plot_test PRIVATE colocate_report)
colocate_add_test(report_test report_test.cpp)
target_link_libraries(report_test PRIVATE colocate_report)
