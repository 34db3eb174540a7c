# idl/wire/: conversions between the DDS types (idl/) and storage's values, with the
# receiver-side checks of the IDL's contracts. Shared by the server and the client library; no
# DDS entities and no SQLite (colocate_storage_types, not colocate_storage).
add_library(colocate_wire
  batch.cpp
  history.cpp
  measurements.cpp
  names_and_enums.cpp
  result_get.cpp
)
target_include_directories(colocate_wire PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_wire PUBLIC colocate_idl colocate_storage_types
                      PRIVATE colocate_calib_geometry colocate_warnings)
