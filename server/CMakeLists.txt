# server/: the calibration service. Composes calib/ (the mathematics) and storage/ (SQLite) and
# serves them over DDS (idl/dds, idl/wire). Libraries:
#   colocate_server_solve    solves from stored measurements (no DDS, no writes)
#   colocate_server_publish  UserProfile / DeviceState messages from stored results
#   colocate_server_core     the service: ingest, solves, admin, publication (DDS)
# and the program colocate-server.
add_subdirectory(solve)
add_subdirectory(publish)
add_subdirectory(core)

add_executable(colocate-server main.cpp)
target_compile_definitions(colocate-server PRIVATE COLOCATE_VERSION="${PROJECT_VERSION}")
target_link_libraries(colocate-server PRIVATE colocate_server_core colocate_server_publish
                      colocate_cli_args colocate_warnings)

include(GNUInstallDirs)
install(TARGETS colocate-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Deployment files: the Fast DDS profiles and the systemd unit.
install(FILES ${PROJECT_SOURCE_DIR}/deploy/fastdds-lan.xml
              ${PROJECT_SOURCE_DIR}/deploy/fastdds-loopback.xml
              ${PROJECT_SOURCE_DIR}/deploy/colocate-server.service
        DESTINATION ${CMAKE_INSTALL_DATADIR}/colocate)
