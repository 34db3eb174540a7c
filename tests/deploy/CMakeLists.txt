# deploy/: the shipped deployment profiles, tried in network namespaces the tests make themselves
# (never on the machine's real network).
colocate_add_test(fastdds_lan_test fastdds_lan_test.cpp)
add_dependencies(fastdds_lan_test colocate colocate-server)
target_compile_definitions(fastdds_lan_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>"
  COLOCATE_LAN_PROFILE="${PROJECT_SOURCE_DIR}/deploy/fastdds-lan.xml"
  COLOCATE_PKI_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/pki.sh")

# deploy/pki.sh checked with openssl: layout, signatures, grants per role, rerun, rotate, revoke.
colocate_add_test(pki_test pki_test.cpp)
target_compile_definitions(pki_test PRIVATE
  COLOCATE_PKI_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/pki.sh")
