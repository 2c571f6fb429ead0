cmake_minimum_required(VERSION 3.24)
project(lsc VERSION 0.1 LANGUAGES CXX)

# Release with -O3 unless the user asks otherwise.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(LSC_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)
option(LSC_BUILD_TESTS "Build the doctest unit tests" ON)
option(LSC_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(LSC_SANITIZE "Build with ASan+UBSan" OFF)
option(LSC_WERROR "Treat compiler warnings as errors (CI)" OFF)

add_compile_options(-Wall -Wextra)
if(LSC_WERROR)
  add_compile_options(-Werror)
endif()
if(LSC_NATIVE)
  add_compile_options(-march=native)
endif()
if(LSC_SANITIZE)
  # Undefined behaviour stops the test (a report alone would pass it).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(embree 3 REQUIRED)
# The core reads and writes EXR (OpenEXR), PNG (libpng) and PFM itself;
# OpenImageIO (~260 shared libraries on Debian, ~0.5 s to load) is only
# linked into the lsc_oiio module, which the core dlopen()s the first time
# another image format is needed (src/core/image/oiio_module_abi.h).
find_package(OpenEXR REQUIRED)
find_package(PNG REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(TBB REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
# Debian's OpenImageIO config names /usr/include/opencv4 even when OpenCV is
# not installed; drop include directories that do not exist.
get_target_property(_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
if(_oiio_inc)
  set(_oiio_inc_ok)
  foreach(d ${_oiio_inc})
    if(EXISTS "${d}")
      list(APPEND _oiio_inc_ok "${d}")
    endif()
  endforeach()
  set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_inc_ok}")
endif()

# Each source tree is one library; files are globbed so that adding a plugin
# is adding a file (plugins register themselves by scene-file name).
# An empty translation unit keeps a library valid while its folder is empty.
file(WRITE ${CMAKE_BINARY_DIR}/lsc_empty.cpp "// intentionally empty\n")
file(GLOB_RECURSE LSC_CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cpp)
add_library(lsc_core OBJECT ${LSC_CORE_SOURCES} ${CMAKE_BINARY_DIR}/lsc_empty.cpp)
# Core headers are included relative to src/core ("math/vecmath.h"), the
# others relative to src ("lsc/metrics.h", "app/command_line.h").
target_include_directories(lsc_core PUBLIC src/core src)
target_link_libraries(lsc_core PUBLIC embree OpenEXR::OpenEXR PNG::PNG TBB::tbb ZLIB::ZLIB Threads::Threads
  ${CMAKE_DL_LIBS})

# The OpenImageIO module: built with every program that uses the core, found
# next to the executable or at its build path (image/oiio_module.h).
add_library(lsc_oiio MODULE src/modules/lsc_oiio.cpp)
set_target_properties(lsc_oiio PROPERTIES PREFIX "" OUTPUT_NAME lsc_oiio
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(lsc_oiio PRIVATE src/core src)
target_link_libraries(lsc_oiio PRIVATE OpenImageIO::OpenImageIO)
set_source_files_properties(src/core/image/oiio_module.cpp PROPERTIES COMPILE_DEFINITIONS
  "LSC_OIIO_MODULE_NAME=\"$<TARGET_FILE_NAME:lsc_oiio>\";LSC_OIIO_MODULE_BUILD_PATH=\"$<TARGET_FILE:lsc_oiio>\"")
add_dependencies(lsc_core lsc_oiio)
# The voxel terms' loop vectorises only without errno for std::sqrt (the file says why).
set_source_files_properties(src/core/integrator/voxel_terms.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)

file(GLOB_RECURSE LSC_INTEGRATOR_SOURCES CONFIGURE_DEPENDS src/integrators/*.cpp)
add_library(lsc_integrators OBJECT ${LSC_INTEGRATOR_SOURCES} ${CMAKE_BINARY_DIR}/lsc_empty.cpp)
target_link_libraries(lsc_integrators PUBLIC lsc_core)

file(GLOB_RECURSE LSC_LSC_SOURCES CONFIGURE_DEPENDS src/lsc/*.cpp)
# The light mixer page's script and style (src/lsc/mixer/), compiled in as
# char arrays: the page is written by the program, nothing is read at run time.
set(LSC_MIXER_ASSETS "kMixerJs=${PROJECT_SOURCE_DIR}/src/lsc/mixer/mixer.js|kMixerCss=${PROJECT_SOURCE_DIR}/src/lsc/mixer/mixer.css")
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/mixer_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_BINARY_DIR}/mixer_assets.cpp -DNAMESPACE=lsc::mixer_assets
          "-DASSETS=${LSC_MIXER_ASSETS}" -P ${PROJECT_SOURCE_DIR}/cmake/embed_assets.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/cmake/embed_assets.cmake ${PROJECT_SOURCE_DIR}/src/lsc/mixer/mixer.js
          ${PROJECT_SOURCE_DIR}/src/lsc/mixer/mixer.css
  COMMENT "Embedding the light mixer's page assets" VERBATIM)
add_library(lsc_lsc OBJECT ${LSC_LSC_SOURCES} ${CMAKE_BINARY_DIR}/mixer_assets.cpp ${CMAKE_BINARY_DIR}/lsc_empty.cpp)
target_link_libraries(lsc_lsc PUBLIC lsc_core)

# Plugins register from static initialisers, so every object file must be
# linked even when nothing references it by symbol: the libraries are object
# libraries whose objects go into every program (compiled once, shared).
add_library(lsc_all INTERFACE)
target_link_libraries(lsc_all INTERFACE lsc_core lsc_integrators lsc_lsc)
target_sources(lsc_all INTERFACE $<TARGET_OBJECTS:lsc_core>
  $<TARGET_OBJECTS:lsc_integrators> $<TARGET_OBJECTS:lsc_lsc>)

file(GLOB LSC_APP_SOURCES CONFIGURE_DEPENDS src/app/*.cpp)
add_executable(lsc-pbrt ${LSC_APP_SOURCES})
target_link_libraries(lsc-pbrt PRIVATE lsc_all)

# ../shared (pbrt-v3's reference renders, the scene corpus) next to the
# checkout; a checkout elsewhere (a git worktree) points at it with
# -DLSC_SHARED_DIR=/path/to/shared. Tests and benchmarks skip what needs it
# when it is absent.
set(LSC_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "the shared folder with refs/ and pbrt-v3-scenes/")
if(LSC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LSC_BUILD_FUZZ)
  set(LSC_ROOT ${PROJECT_SOURCE_DIR})  # tests/fuzz also configures stand-alone
  add_subdirectory(tests/fuzz)
endif()
file(GLOB LSC_BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
foreach(src ${LSC_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} ${src})
  target_link_libraries(bench_${name} PRIVATE lsc_all)
  target_compile_definitions(bench_${name} PRIVATE LSC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LSC_SHARED_DIR="${LSC_SHARED_DIR}")
endforeach()
# bench_truth is the truth test's harness (tests/lsc_truth) with bench defaults.
if(TARGET bench_truth)
  target_sources(bench_truth PRIVATE tests/lsc_truth/truth_cli.cpp tests/lsc_truth/truth_harness.cpp)
  target_include_directories(bench_truth PRIVATE tests/lsc_truth)
  target_compile_definitions(bench_truth PRIVATE
    LSC_TRUTH_SCENES="${PROJECT_SOURCE_DIR}/tests/lsc_truth/scenes" LSC_PBRT_EXE="$<TARGET_FILE:lsc-pbrt>")
  add_dependencies(bench_truth lsc-pbrt)
endif()
