# clients/lib/: the client library for workbench applications and measurement clients
# (namespace colocate::client): profile and device-state subscriptions, applying them, recording
# with acknowledgements, solve and administration requests.
#
# Two builds of the same sources:
#   colocate_client         static, for Colocate's own programs and tests;
#   colocate_client_shared  libcolocate_client.so, the installed package's Colocate::client. It
#                           carries Colocate's static libraries inside, so an application needs
#                           only Fast DDS, Eigen and nlohmann-json besides it.
set(colocate_client_sources
  admin_client.cpp
  apply.cpp
  connection.cpp
  device_calibration.cpp
  device_state_subscription.cpp
  message_checks.cpp
  profile.cpp
  profile_composition.cpp
  profile_subscription.cpp
  recorder.cpp
  solve_client.cpp
  status_names.cpp
)
set(colocate_client_internal_libs colocate_dds colocate_wire colocate_calib_phantom
    colocate_calib_tracker colocate_calib_geometry colocate_calib_projector_correction)

add_library(colocate_client STATIC ${colocate_client_sources})
target_include_directories(colocate_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_client PUBLIC ${colocate_client_internal_libs} Eigen3::Eigen
                      PRIVATE colocate_warnings)

# The shared build links the static libraries into itself: they must be position independent.
set_property(TARGET colocate_dds colocate_wire colocate_storage_types colocate_calib_phantom
             colocate_calib_tracker colocate_calib_geometry colocate_calib_solver
             colocate_calib_projector_correction PROPERTY POSITION_INDEPENDENT_CODE ON)
add_library(colocate_client_shared SHARED ${colocate_client_sources})
set_target_properties(colocate_client_shared PROPERTIES
  OUTPUT_NAME colocate_client
  EXPORT_NAME client
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(colocate_client_shared
  PUBLIC $<INSTALL_INTERFACE:include/colocate> $<INSTALL_INTERFACE:include/colocate/idl>)
target_link_libraries(colocate_client_shared
  PUBLIC fastrtps fastcdr Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE ${colocate_client_internal_libs} colocate_warnings)
add_library(Colocate::client ALIAS colocate_client_shared)

# The installed package: find_package(Colocate) and link Colocate::client.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS colocate_client_shared EXPORT ColocateTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Headers keep their paths from the source root ("clients/lib/profile.hpp"), so an application
# includes them exactly as Colocate's own code does. calib/ is headers of value types and pure
# mathematics; storage/ contributes the value-type headers (and names.hpp) wire.hpp includes.
set(colocate_include_dir ${CMAKE_INSTALL_INCLUDEDIR}/colocate)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/clients/lib/ DESTINATION ${colocate_include_dir}/clients/lib
        FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_SOURCE_DIR}/idl/dds/endpoint.hpp
              ${PROJECT_SOURCE_DIR}/idl/dds/participant.hpp
              ${PROJECT_SOURCE_DIR}/idl/dds/qos.hpp
              ${PROJECT_SOURCE_DIR}/idl/dds/request_reply.hpp
              ${PROJECT_SOURCE_DIR}/idl/dds/security.hpp
              ${PROJECT_SOURCE_DIR}/idl/dds/server_writer_gate.hpp
              ${PROJECT_SOURCE_DIR}/idl/dds/topics.hpp
              ${PROJECT_SOURCE_DIR}/idl/dds/type_support.hpp
        DESTINATION ${colocate_include_dir}/idl/dds)
install(FILES ${PROJECT_SOURCE_DIR}/idl/wire/wire.hpp
        DESTINATION ${colocate_include_dir}/idl/wire)
install(FILES ${PROJECT_SOURCE_DIR}/storage/measurements.hpp
              ${PROJECT_SOURCE_DIR}/storage/names.hpp
              ${PROJECT_SOURCE_DIR}/storage/results.hpp
              ${PROJECT_SOURCE_DIR}/storage/sessions.hpp
        DESTINATION ${colocate_include_dir}/storage)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/calib/ DESTINATION ${colocate_include_dir}/calib
        FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_BINARY_DIR}/idl/generated/idl/colocate.h
              ${PROJECT_BINARY_DIR}/idl/generated/idl/colocatePubSubTypes.h
              ${PROJECT_BINARY_DIR}/idl/generated/idl/colocateTypeObject.h
        DESTINATION ${colocate_include_dir}/idl)

set(colocate_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/Colocate)
install(EXPORT ColocateTargets NAMESPACE Colocate:: DESTINATION ${colocate_cmake_dir})
configure_package_config_file(ColocateConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/ColocateConfig.cmake INSTALL_DESTINATION ${colocate_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ColocateConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ColocateConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/ColocateConfigVersion.cmake
        DESTINATION ${colocate_cmake_dir})
