# idl/ tests: the protocol both ends speak (DDS plumbing, wire checks, stored result forms).
add_subdirectory(dds)
add_subdirectory(wire)
add_subdirectory(estimates)
add_subdirectory(cli)
