# Device readers: the Fastrak protocol on hand-worked records; the serial path through a
# pseudo-terminal served by the simulated Fastrak; the PHANToM joint stream over a pipe, a
# loopback socket and a file.
colocate_add_test(fastrak_protocol_test fastrak_protocol_test.cpp)
target_link_libraries(fastrak_protocol_test PRIVATE colocate_devices_fastrak)

colocate_add_test(fastrak_serial_test fastrak_serial_test.cpp)
target_link_libraries(fastrak_serial_test PRIVATE colocate_devices_fastrak colocate_sim_fastrak)

colocate_add_test(joint_stream_test joint_stream_test.cpp)
target_link_libraries(joint_stream_test PRIVATE colocate_devices_phantom colocate_sim_arm_stream
                      colocate_sim_phantom)

colocate_add_test(serial_port_test serial_port_test.cpp)
target_link_libraries(serial_port_test PRIVATE colocate_devices_serial util)
