cmake_minimum_required(VERSION 3.25)
project(keypose_consumer LANGUAGES CXX)
find_package(keypose REQUIRED)
# Every public header, compiled and linked outside the keypose tree.
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE keypose::keypose keypose::keypose_render)
target_compile_definitions(consumer PRIVATE KEYPOSE_EXPECTED_VERSION="${keypose_VERSION}")
# The program of docs/library.md.
add_executable(example example.cpp)
target_link_libraries(example PRIVATE keypose::keypose keypose::keypose_render)
