# A workbench application built against the installed Colocate package, as a user would write
# it: nothing but find_package(Colocate) and Colocate::client.
cmake_minimum_required(VERSION 3.22)
project(ColocateConsumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Colocate 0.1 REQUIRED)
add_executable(colocate_consumer main.cpp)
target_link_libraries(colocate_consumer PRIVATE Colocate::client)
