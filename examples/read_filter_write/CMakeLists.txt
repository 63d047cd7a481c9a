# Reads a cloud, voxel-downsamples it and writes the result, against an installed cloudforge:
#   cmake -S examples/read_filter_write -B build-example -DCMAKE_PREFIX_PATH=/usr/local
cmake_minimum_required(VERSION 3.25)
project(cloudforge_read_filter_write LANGUAGES CXX)

find_package(cloudforge REQUIRED)

add_executable(read_filter_write main.cpp)
target_compile_features(read_filter_write PRIVATE cxx_std_20)
target_link_libraries(read_filter_write PRIVATE cloudforge::cloudforge)
