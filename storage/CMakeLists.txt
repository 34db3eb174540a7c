# storage/: the server's memory. Calibration history per user and per application in SQLite
# (WAL, synchronous=FULL, numbered migrations). Depends on SQLite and nlohmann-json only: it
# stores what the server hands it and knows nothing of calib/, DDS or file formats.

# The value types' text forms and checks (names.hpp: ToString/Parse*, ValidateName,
# ValidateMeasurement, SerializeJson), without SQLite, so client programs can share them.
add_library(colocate_storage_types names.cpp)
target_include_directories(colocate_storage_types PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_storage_types PUBLIC nlohmann_json::nlohmann_json
                      PRIVATE colocate_warnings)

add_library(colocate_storage
  export.cpp
  maintenance.cpp
  measurement_rows.cpp
  profile.cpp
  reader.cpp
  schema.cpp
  sqlite.cpp
  store.cpp
  store_results.cpp
)
target_include_directories(colocate_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_storage PUBLIC colocate_storage_types nlohmann_json::nlohmann_json
                      PRIVATE SQLite::SQLite3 colocate_warnings)
