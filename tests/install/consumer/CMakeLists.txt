# A project outside the tree that uses the installed engine through find_package.
cmake_minimum_required(VERSION 3.25)
project(shearcell_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(shearcell 0.2 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE shearcell::core)
