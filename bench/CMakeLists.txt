file(GLOB CLOUDFORGE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${CLOUDFORGE_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE cloudforge::cloudforge benchmark::benchmark)
  target_compile_options(${name} PRIVATE ${CLOUDFORGE_WARNINGS})
endforeach()
# The LOD tree and its cache live in the viewer library.
target_link_libraries(bench_lod PRIVATE cloudforge::viewer)

add_executable(read_timer read_timer.cpp)
target_link_libraries(read_timer PRIVATE cloudforge::cloudforge)
target_compile_options(read_timer PRIVATE ${CLOUDFORGE_WARNINGS})

add_executable(filter_timer filter_timer.cpp)
target_link_libraries(filter_timer PRIVATE cloudforge::cloudforge)
target_compile_options(filter_timer PRIVATE ${CLOUDFORGE_WARNINGS})

# Registration trial sets and our side of bench/compare_registration.sh.
add_executable(registration_trials registration_trials.cpp)
target_link_libraries(registration_trials PRIVATE cloudforge::cloudforge)
target_compile_options(registration_trials PRIVATE ${CLOUDFORGE_WARNINGS})

# Our side and the scorer of bench/compare_simplify.sh.
add_executable(simplify_timer simplify_timer.cpp)
target_link_libraries(simplify_timer PRIVATE cloudforge::cloudforge)
target_compile_options(simplify_timer PRIVATE ${CLOUDFORGE_WARNINGS})

# Our side of bench/compare_organized_mesh.sh.
add_executable(organized_mesh_timer organized_mesh_timer.cpp)
target_link_libraries(organized_mesh_timer PRIVATE cloudforge::cloudforge)
target_compile_options(organized_mesh_timer PRIVATE ${CLOUDFORGE_WARNINGS})

# Our side of bench/compare_greedy_projection.sh.
add_executable(greedy_projection_timer greedy_projection_timer.cpp)
target_link_libraries(greedy_projection_timer PRIVATE cloudforge::cloudforge)
target_compile_options(greedy_projection_timer PRIVATE ${CLOUDFORGE_WARNINGS})

# Our side of bench/compare_segmentation.sh.
add_executable(sac_timer sac_timer.cpp)
target_link_libraries(sac_timer PRIVATE cloudforge::cloudforge)
target_compile_options(sac_timer PRIVATE ${CLOUDFORGE_WARNINGS})

# Our side of bench/compare_hulls.sh.
add_executable(hull_timer hull_timer.cpp)
target_link_libraries(hull_timer PRIVATE cloudforge::cloudforge)
target_compile_options(hull_timer PRIVATE ${CLOUDFORGE_WARNINGS})

# Our side of bench/compare_clustering.sh (Euclidean clusters, DBSCAN).
add_executable(cluster_timer cluster_timer.cpp)
target_link_libraries(cluster_timer PRIVATE cloudforge::cloudforge)
target_compile_options(cluster_timer PRIVATE ${CLOUDFORGE_WARNINGS})

# Our side of bench/compare_poisson.sh.
add_executable(poisson_timer poisson_timer.cpp)
target_link_libraries(poisson_timer PRIVATE cloudforge::cloudforge)
target_compile_options(poisson_timer PRIVATE ${CLOUDFORGE_WARNINGS})

add_executable(tabletop_timer tabletop_timer.cpp)
target_link_libraries(tabletop_timer PRIVATE cloudforge::cloudforge)
target_compile_options(tabletop_timer PRIVATE ${CLOUDFORGE_WARNINGS})

# Our side of bench/compare_supervoxels.sh.
add_executable(supervoxel_timer supervoxel_timer.cpp)
target_link_libraries(supervoxel_timer PRIVATE cloudforge::cloudforge)
target_compile_options(supervoxel_timer PRIVATE ${CLOUDFORGE_WARNINGS})

# Our side of bench/compare_region_growing.sh (region growing, colour, organized planes).
add_executable(region_growing_timer region_growing_timer.cpp)
target_link_libraries(region_growing_timer PRIVATE cloudforge::cloudforge)
target_compile_options(region_growing_timer PRIVATE ${CLOUDFORGE_WARNINGS})

# Our side of bench/compare_tsdf.sh.
add_executable(tsdf_timer tsdf_timer.cpp)
target_link_libraries(tsdf_timer PRIVATE cloudforge::cloudforge)
target_compile_options(tsdf_timer PRIVATE ${CLOUDFORGE_WARNINGS})

# Our side of bench/compare_odometry.sh; its synthetic pair is the tests' analytic scene.
add_executable(odometry_timer odometry_timer.cpp ${PROJECT_SOURCE_DIR}/tests/rgbd/rgbd_scene.cpp)
target_include_directories(odometry_timer PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(odometry_timer PRIVATE cloudforge::cloudforge)
target_compile_options(odometry_timer PRIVATE ${CLOUDFORGE_WARNINGS})

# The synthetic sequence (frames, intrinsics, true poses, meshes) of bench/compare_rgbd_trajectory.sh.
add_executable(rgbd_sequence_writer rgbd_sequence_writer.cpp)
target_include_directories(rgbd_sequence_writer PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(rgbd_sequence_writer PRIVATE cloudforge::cloudforge)
target_compile_options(rgbd_sequence_writer PRIVATE ${CLOUDFORGE_WARNINGS})

# The synthetic big cloud of bench/viewer_large_cloud.sh.
add_executable(large_cloud_writer large_cloud_writer.cpp)
target_link_libraries(large_cloud_writer PRIVATE cloudforge::cloudforge)
target_compile_options(large_cloud_writer PRIVATE ${CLOUDFORGE_WARNINGS})
