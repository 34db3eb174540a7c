# DDS tests: real participants on loopback, real second processes (dds_peer), a domain id of
# each test's own (dds_test_support.hpp). Target names carry dds_ (they are global).
colocate_add_test(dds_idl_roundtrip_test idl_roundtrip_test.cpp)
target_link_libraries(dds_idl_roundtrip_test PRIVATE colocate_idl)
target_include_directories(dds_idl_roundtrip_test PRIVATE ${PROJECT_SOURCE_DIR})

# The request types' guard on outside bytes (BoundedPubSubType), without a participant.
colocate_add_test(dds_topics_test topics_test.cpp asan_options.cpp)
target_link_libraries(dds_topics_test PRIVATE colocate_dds)

add_executable(dds_peer dds_peer.cpp asan_options.cpp)
target_link_libraries(dds_peer PRIVATE colocate_dds colocate_warnings)

foreach(unit pubsub endpoint request_reply participant security peer_identity server_writer_gate)
  colocate_add_test(dds_${unit}_test ${unit}_test.cpp asan_options.cpp)
  target_link_libraries(dds_${unit}_test PRIVATE colocate_dds)
  add_dependencies(dds_${unit}_test dds_peer)
  target_compile_definitions(dds_${unit}_test PRIVATE
    COLOCATE_DDS_PEER="$<TARGET_FILE:dds_peer>"
    COLOCATE_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy")
endforeach()
# peer_identity_test reads pki.sh's certificates itself (their DER subject and one-line form).
target_link_libraries(dds_peer_identity_test PRIVATE OpenSSL::Crypto)
target_link_libraries(dds_server_writer_gate_test PRIVATE OpenSSL::Crypto)
