# Builds a kd-tree over a cloud and prints the k nearest neighbours of a query point, against an
# installed cloudforge:
#   cmake -S examples/knn_query -B build-example -DCMAKE_PREFIX_PATH=/usr/local
cmake_minimum_required(VERSION 3.25)
project(cloudforge_knn_query LANGUAGES CXX)

find_package(cloudforge REQUIRED)

add_executable(knn_query main.cpp)
target_compile_features(knn_query PRIVATE cxx_std_20)
target_link_libraries(knn_query PRIVATE cloudforge::cloudforge)
