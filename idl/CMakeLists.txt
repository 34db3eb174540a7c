# idl/: Colocate's DDS types. fastddsgen 2.3 generates the C++ types, their PubSubTypes and
# TypeObjects (needed by content-filtered topics) into the build tree at build time; the
# generated sources are never committed and are compiled without Colocate's warning flags.
find_program(COLOCATE_FASTDDSGEN fastddsgen REQUIRED)

set(colocate_idl_source ${CMAKE_CURRENT_SOURCE_DIR}/colocate.idl)
set(colocate_idl_out ${CMAKE_CURRENT_BINARY_DIR}/generated/idl)
set(colocate_idl_names colocate.h colocate.cxx colocatePubSubTypes.h colocatePubSubTypes.cxx
    colocateTypeObject.h colocateTypeObject.cxx)
list(TRANSFORM colocate_idl_names PREPEND ${colocate_idl_out}/ OUTPUT_VARIABLE
     colocate_idl_generated)

add_custom_command(
  OUTPUT ${colocate_idl_generated}
  COMMAND ${CMAKE_COMMAND} -DFASTDDSGEN=${COLOCATE_FASTDDSGEN} -DIDL=${colocate_idl_source}
          -DOUT=${colocate_idl_out} "-DOUTPUTS=${colocate_idl_names}"
          -DSTRIP=${CMAKE_CURRENT_SOURCE_DIR}/strip_type_registration.cmake
          -P ${CMAKE_CURRENT_SOURCE_DIR}/generate_idl.cmake
  DEPENDS ${colocate_idl_source} ${CMAKE_CURRENT_SOURCE_DIR}/strip_type_registration.cmake
          ${CMAKE_CURRENT_SOURCE_DIR}/generate_idl.cmake
  COMMENT "fastddsgen: generating C++ for idl/colocate.idl"
  VERBATIM
)

add_library(colocate_idl
  ${colocate_idl_out}/colocate.cxx
  ${colocate_idl_out}/colocatePubSubTypes.cxx
  ${colocate_idl_out}/colocateTypeObject.cxx
)
# Consumers include "idl/colocate.h", "idl/colocatePubSubTypes.h", "idl/colocateTypeObject.h";
# the generated files include each other without a directory, hence both paths. SYSTEM: the
# generated headers do not pass -Wshadow -Wpedantic -Werror of the code that includes them.
target_include_directories(colocate_idl SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated
                           ${colocate_idl_out})
target_link_libraries(colocate_idl PUBLIC fastrtps fastcdr)
# Generated code is not ours to fix: no -Werror, and silence its known noise.
target_compile_options(colocate_idl PRIVATE -w)
set_target_properties(colocate_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The protocol both ends speak, on top of the generated types: Fast DDS participants, QoS and
# request/reply (dds), the receiver-side checks of every message (wire), the stored result forms
# (estimates); and the command-line parser both programs share (cli).
add_subdirectory(dds)
add_subdirectory(wire)
add_subdirectory(estimates)
add_subdirectory(cli)
