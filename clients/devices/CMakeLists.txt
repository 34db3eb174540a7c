# Device readers (clients/devices): a serial line through termios and the Polhemus Fastrak's
# protocol, the PHANToM joint stream. Standard library, POSIX and Eigen only (no DDS, no SQL).
add_library(colocate_devices_serial serial/serial_port.cpp)
target_include_directories(colocate_devices_serial PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_devices_serial PRIVATE colocate_warnings)

add_library(colocate_devices_fastrak fastrak/fastrak_protocol.cpp fastrak/fastrak_device.cpp)
target_include_directories(colocate_devices_fastrak PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_devices_fastrak PUBLIC colocate_devices_serial colocate_calib_geometry
                      Eigen3::Eigen PRIVATE colocate_warnings)
