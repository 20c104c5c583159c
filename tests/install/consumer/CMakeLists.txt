# A program outside rtwave's tree that uses the installed package, as a user's project would.
cmake_minimum_required(VERSION 3.25)
project(rtwave_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(rtwave 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE rtwave::rtwave)
