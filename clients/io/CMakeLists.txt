# File formats at the edge of the system: CSV measurement files and JSON model/result files.
add_library(colocate_io csv_table.cpp json_file.cpp)
target_include_directories(colocate_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_io PUBLIC colocate_calib_geometry nlohmann_json::nlohmann_json
                      PRIVATE colocate_warnings)
