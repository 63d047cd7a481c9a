# libFuzzer targets for the file parsers; configure with clang and CLOUDFORGE_BUILD_FUZZ=ON
# (scripts/fuzz.sh does this; the whole build then carries ASan + UBSan + fuzzer coverage).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CLOUDFORGE_BUILD_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++)")
endif()
foreach(name pcd ply obj xyz)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE cloudforge::cloudforge)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
