# The server's solves against real SQLite files with simulated measurements (fixed seeds).
colocate_add_test(solve_test solve_test.cpp solve_registration_test.cpp solve_view_test.cpp)
target_link_libraries(solve_test PRIVATE colocate_server_solve colocate_storage
                      colocate_sim_phantom colocate_sim_tracker colocate_sim_registration
                      colocate_io_phantom)

# Issue 12: the workbench's declared noise model, the tracker registration's residual test.
colocate_add_test(solve_noise_test solve_noise_test.cpp)
target_link_libraries(solve_noise_test PRIVATE colocate_server_solve colocate_storage
                      colocate_sim_tracker colocate_sim_registration colocate_io_phantom)

# Issue 12's first table over the service: each unit or convention mistake refused or a candidate.
colocate_add_test(solve_unit_mistakes_test solve_unit_mistakes_test.cpp)
target_link_libraries(solve_unit_mistakes_test PRIVATE colocate_server_solve colocate_storage
                      colocate_sim_phantom colocate_sim_tracker colocate_sim_registration
                      colocate_io_phantom)

# What server/solve stores, server/publish reads back (the estimate forms agree).
colocate_add_test(solve_publish_test solve_publish_test.cpp)
target_link_libraries(solve_publish_test PRIVATE colocate_server_solve colocate_server_publish
                      colocate_storage colocate_sim_phantom colocate_sim_tracker
                      colocate_sim_registration colocate_io_phantom)

# The calibration chain: raw tracker-link samples through the active PHANToM result, provenance
# and staleness.
colocate_add_test(solve_chain_test solve_chain_test.cpp)
target_link_libraries(solve_chain_test PRIVATE colocate_server_solve colocate_storage
                      colocate_sim_raw_link colocate_io colocate_estimates)

# The stages after the tracker in raw form (screen, pivot, eyes) through their upstream results.
colocate_add_test(solve_raw_stages_test solve_raw_stages_test.cpp)
target_link_libraries(solve_raw_stages_test PRIVATE colocate_server_solve colocate_storage
                      colocate_sim_raw_link colocate_sim_workbench colocate_io colocate_estimates
                      colocate_calib_registration)

# The projector stage: solved, accepted by its residuals, published.
colocate_add_test(solve_projector_test solve_projector_test.cpp)
target_link_libraries(solve_projector_test PRIVATE colocate_server_solve colocate_server_publish
                      colocate_storage colocate_sim_registration colocate_estimates)
