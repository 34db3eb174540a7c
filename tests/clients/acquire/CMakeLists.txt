# The guided acquisition's logic: stillness on record streams, pivot coverage.
colocate_add_test(stillness_test stillness_test.cpp)
target_link_libraries(stillness_test PRIVATE colocate_acquire)
