# idl/dds/: Colocate's Fast DDS plumbing, shared by the server and the client library:
# loopback-only participants (or an XML profile), the QoS classes, typed endpoints and
# request/reply by hand.
add_library(colocate_dds
  participant.cpp
  peer_identity.cpp
  qos.cpp
  request_reply.cpp
  security.cpp
)
target_include_directories(colocate_dds PUBLIC ${PROJECT_SOURCE_DIR})
# OpenSSL: only peer_identity.cpp (checking announced certificate subjects).
target_link_libraries(colocate_dds PUBLIC colocate_idl fastrtps fastcdr Threads::Threads
                      PRIVATE colocate_warnings OpenSSL::Crypto)
