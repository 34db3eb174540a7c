# Server tests: real SQLite files, simulated devices with fixed seeds.
add_subdirectory(solve)
add_subdirectory(publish)
add_subdirectory(core)
