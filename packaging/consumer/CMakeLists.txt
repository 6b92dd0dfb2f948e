# A project of a machine folder's user: the installed CMake package, linked statically.
cmake_minimum_required(VERSION 3.16)
project(consumer C)
find_package(gantrytau REQUIRED)
add_executable(consumer main.c)
target_link_libraries(consumer gantrytau::gantrytau_static)
