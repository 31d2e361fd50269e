# A project outside the tree that uses an installed zenith.
cmake_minimum_required(VERSION 3.22)
project(zenith_consumer LANGUAGES CXX)
find_package(zenith 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE zenith::core)
