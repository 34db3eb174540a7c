# clients/: file formats (io), the workbench simulator (sim) and the `colocate` command (cli).
add_subdirectory(io)
add_subdirectory(io/phantom)
add_subdirectory(io/registration)
add_subdirectory(io/tracker)
add_subdirectory(sim/phantom)
add_subdirectory(sim/tracker)
add_subdirectory(sim/registration)
add_subdirectory(cli)
