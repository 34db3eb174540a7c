# calib/: the pure mathematics of Colocate. Depends on Eigen and Ceres only: no DDS, no SQL, no
# file formats (those live in clients/io). Each subdirectory is one small library.
add_subdirectory(geometry)
add_subdirectory(solver)
add_subdirectory(phantom)
add_subdirectory(tracker)
add_subdirectory(registration)
add_subdirectory(visual)
