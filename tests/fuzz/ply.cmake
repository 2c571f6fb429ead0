# libFuzzer target for the PLY reader; include()d from tests/fuzz/CMakeLists.txt
# after LSC_ROOT and LSC_FUZZ_FLAGS are set:
#   cmake --build build-fuzz --target ply_fuzz
#   ./build-fuzz/ply_fuzz -max_len=65536 tests/fuzz/corpus_ply
find_package(ZLIB REQUIRED)
add_executable(ply_fuzz
  ${LSC_ROOT}/tests/fuzz/ply_fuzz.cpp
  ${LSC_ROOT}/src/core/geometry/ply.cpp
  ${LSC_ROOT}/src/core/util/atomic_file.cpp
  ${LSC_ROOT}/src/core/util/input_files.cpp)
target_include_directories(ply_fuzz PRIVATE ${LSC_ROOT}/src/core ${LSC_ROOT}/src)
target_compile_options(ply_fuzz PRIVATE ${LSC_FUZZ_FLAGS})
target_link_libraries(ply_fuzz PRIVATE ZLIB::ZLIB)
target_link_options(ply_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
