# clients/: file formats (io), the workbench simulator (sim) and the `colocate` command (cli).
add_subdirectory(io)
add_subdirectory(cli)
