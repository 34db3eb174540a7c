# deploy/: the shipped deployment profiles, tried in network namespaces the tests make themselves
# (never on the machine's real network).
colocate_add_test(fastdds_lan_test fastdds_lan_test.cpp)
target_include_directories(fastdds_lan_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(fastdds_lan_test colocate colocate-server)
target_compile_definitions(fastdds_lan_test PRIVATE
  COLOCATE_BINARY="$<TARGET_FILE:colocate>"
  COLOCATE_SERVER_BINARY="$<TARGET_FILE:colocate-server>"
  COLOCATE_LAN_PROFILE="${PROJECT_SOURCE_DIR}/deploy/fastdds-lan.xml"
  COLOCATE_PKI_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/pki.sh")

# deploy/pki.sh checked with openssl: layout, signatures, grants per role, rerun, rotate, revoke.
colocate_add_test(pki_test pki_test.cpp)
target_include_directories(pki_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(pki_test PRIVATE
  COLOCATE_PKI_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/pki.sh")

# deploy/demo.sh --security DIR really run: its pki.sh step, then the whole secured demo.
colocate_add_test(demo_sh_test demo_sh_test.cpp)
target_include_directories(demo_sh_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(demo_sh_test colocate colocate-server)
target_link_libraries(demo_sh_test PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(demo_sh_test PRIVATE
  COLOCATE_BUILD_DIR="${PROJECT_BINARY_DIR}"
  COLOCATE_DEMO_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/demo.sh")
