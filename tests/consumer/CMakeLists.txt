# A user's project: finds an installed sltune and tunes a problem through the library.
cmake_minimum_required(VERSION 3.25)
project(sltune_consumer CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(sltune REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE sltune::sltune)
