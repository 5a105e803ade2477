cmake_minimum_required(VERSION 3.25)
project(keypose_subdir_consumer LANGUAGES CXX)
# keypose's source tree as a subproject, as a game or tool that vendors it would do.
add_subdirectory(${KEYPOSE_SOURCE_DIR} keypose)
add_executable(subdir_consumer main.cpp)
target_link_libraries(subdir_consumer PRIVATE keypose::keypose)
