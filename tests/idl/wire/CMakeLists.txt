# idl/wire tests: real CDR serialisation through the generated PubSubTypes and a real SQLite
# store in a temporary directory (the storage test helpers).
colocate_add_test(wire_test wire_test.cpp)
colocate_add_test(wire_history_test history_test.cpp)
colocate_add_test(wire_result_get_test result_get_test.cpp)
foreach(target wire_test wire_history_test wire_result_get_test)
  target_link_libraries(${target} PRIVATE colocate_wire colocate_storage)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
endforeach()
