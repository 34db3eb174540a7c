# clients/: file formats (io), the client library (lib), the workbench simulator (sim) and the
# `colocate` command (cli). The protocol they speak with the server is in idl/.
add_subdirectory(io)
add_subdirectory(lib)
add_subdirectory(io/phantom)
add_subdirectory(io/registration)
add_subdirectory(io/tracker)
add_subdirectory(sim/phantom)
add_subdirectory(sim/tracker)
add_subdirectory(sim/registration)
add_subdirectory(sim/workbench)
add_subdirectory(report)
add_subdirectory(cli)
