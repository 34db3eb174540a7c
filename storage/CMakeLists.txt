# storage/: the server's memory. Calibration history per user and per application in SQLite
# (WAL, synchronous=FULL, numbered migrations). Depends on SQLite and nlohmann-json only: it
# stores what the server hands it and knows nothing of calib/, DDS or file formats.
add_library(colocate_storage
  export.cpp
  maintenance.cpp
  measurement_rows.cpp
  names.cpp
  reader.cpp
  schema.cpp
  sqlite.cpp
  store.cpp
  store_results.cpp
)
target_include_directories(colocate_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_storage PUBLIC nlohmann_json::nlohmann_json
                      PRIVATE SQLite::SQLite3 colocate_warnings)
