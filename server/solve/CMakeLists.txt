# colocate_server_solve: the server's solves from stored measurements (no DDS, no writes).
# Stores results in idl/estimates' forms (the same forms the command line writes), and uses
# calib/ for the mathematics.
add_library(colocate_server_solve
  noise_model_file.cpp
  solve.cpp
  solve_frames.cpp
  solve_hotspot.cpp
  solve_phantom.cpp
  solve_support.cpp
  solve_tracker.cpp
  solve_view.cpp
)
target_include_directories(colocate_server_solve PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_server_solve
  PUBLIC colocate_storage
  PRIVATE colocate_calib_phantom colocate_calib_tracker colocate_calib_registration
          colocate_estimates colocate_warnings)

# The check of a SolveRequest (the generated types and idl/wire), apart from the server's DDS so
# that the fuzz target of outside bytes can link it.
add_library(colocate_server_solve_request solve_request.cpp)
target_include_directories(colocate_server_solve_request PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(colocate_server_solve_request
  PUBLIC colocate_wire colocate_server_solve PRIVATE colocate_warnings)
