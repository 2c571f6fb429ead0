# libFuzzer targets. Configure with clang, either as part of the project
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DLSC_BUILD_FUZZ=ON -DLSC_BUILD_TESTS=OFF
#   cmake --build build-fuzz --target parser_fuzz
# or stand-alone (needs nothing but clang):
#   CC=clang CXX=clang++ cmake -S tests/fuzz -B build-fuzz && cmake --build build-fuzz
# Only the parser and math sources are linked (no Embree / OIIO), so the
# target builds in seconds and every finding is in the parser.
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.20)
  project(lsc_fuzz LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE RelWithDebInfo)
  endif()
  get_filename_component(LSC_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
else()
  set(LSC_ROOT ${LSC_ROOT})
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "LSC_BUILD_FUZZ needs clang (libFuzzer); fuzz targets skipped")
  return()
endif()

# util/input_files.cpp: the parser checks every file it reads (regular files only).
file(GLOB LSC_PARSER_SOURCES CONFIGURE_DEPENDS
  ${LSC_ROOT}/src/core/parser/*.cpp
  ${LSC_ROOT}/src/core/math/*.cpp
  ${LSC_ROOT}/src/core/util/input_files.cpp)
add_library(lsc_parser STATIC ${LSC_PARSER_SOURCES})
target_include_directories(lsc_parser PUBLIC ${LSC_ROOT}/src/core ${LSC_ROOT}/src)
set(LSC_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
target_compile_options(lsc_parser PRIVATE ${LSC_FUZZ_FLAGS})

add_executable(parser_fuzz parser_fuzz.cpp)
target_compile_options(parser_fuzz PRIVATE ${LSC_FUZZ_FLAGS})
target_link_libraries(parser_fuzz PRIVATE lsc_parser)
target_link_options(parser_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)

# Other fuzz targets keep their own list files here.
if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/ply.cmake)
  include(${CMAKE_CURRENT_LIST_DIR}/ply.cmake)
endif()
