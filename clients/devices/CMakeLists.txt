# Device readers (clients/devices): a serial line through termios and the Polhemus Fastrak's
# protocol, the PHANToM joint stream. Standard library, POSIX and Eigen only (no DDS, no SQL).
add_library(colocate_devices_serial serial/serial_port.cpp)
target_include_directories(colocate_devices_serial PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_devices_serial PRIVATE colocate_warnings)

add_library(colocate_devices_fastrak fastrak/fastrak_protocol.cpp fastrak/fastrak_device.cpp)
target_include_directories(colocate_devices_fastrak PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_devices_fastrak PUBLIC colocate_devices_serial colocate_calib_geometry
                      Eigen3::Eigen PRIVATE colocate_warnings)

add_library(colocate_devices_phantom phantom/joint_stream.cpp)
target_include_directories(colocate_devices_phantom PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_devices_phantom PUBLIC colocate_calib_phantom
                      PRIVATE colocate_warnings)

# The example OpenHaptics adapter (phantom/openhaptics_adapter.cpp): built only where the
# proprietary OpenHaptics SDK is installed (HD/hd.h and libHD); skipped cleanly elsewhere.
find_path(OPENHAPTICS_INCLUDE_DIR HD/hd.h)
find_library(OPENHAPTICS_HD_LIBRARY HD)
if(OPENHAPTICS_INCLUDE_DIR AND OPENHAPTICS_HD_LIBRARY)
  add_executable(colocate-openhaptics-adapter phantom/openhaptics_adapter.cpp)
  target_include_directories(colocate-openhaptics-adapter PRIVATE ${OPENHAPTICS_INCLUDE_DIR})
  target_link_libraries(colocate-openhaptics-adapter PRIVATE ${OPENHAPTICS_HD_LIBRARY}
                        colocate_devices_phantom)
  message(STATUS "OpenHaptics found: building colocate-openhaptics-adapter")
else()
  message(STATUS "OpenHaptics not found: the example adapter clients/devices/phantom/openhaptics_adapter.cpp is not built")
endif()
