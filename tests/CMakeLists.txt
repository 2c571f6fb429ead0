find_package(doctest REQUIRED)
file(GLOB_RECURSE LSC_TEST_SOURCES CONFIGURE_DEPENDS unit/*.cpp)
add_executable(lsc_tests ${LSC_TEST_SOURCES})
# The tests read and write files with OpenImageIO itself, to check that the
# core's EXR/PNG files are what other tools see (the core does not link it).
target_link_libraries(lsc_tests PRIVATE lsc_all doctest::doctest OpenImageIO::OpenImageIO)
target_compile_definitions(lsc_tests PRIVATE
  LSC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LSC_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  LSC_PBRT_EXE="$<TARGET_FILE:lsc-pbrt>")
# One ctest entry per doctest test case, so the summary shows what ran.
list(APPEND CMAKE_MODULE_PATH ${doctest_DIR})
include(doctest)
doctest_discover_tests(lsc_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
