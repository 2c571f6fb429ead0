find_package(doctest REQUIRED)
file(GLOB_RECURSE LSC_TEST_SOURCES CONFIGURE_DEPENDS unit/*.cpp)
add_executable(lsc_tests ${LSC_TEST_SOURCES})
target_link_libraries(lsc_tests PRIVATE lsc_all doctest::doctest)
target_compile_definitions(lsc_tests PRIVATE
  LSC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LSC_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  LSC_PBRT_EXE="$<TARGET_FILE:lsc-pbrt>")
# One ctest entry per doctest test case, so the summary shows what ran.
list(APPEND CMAKE_MODULE_PATH ${doctest_DIR})
include(doctest)
doctest_discover_tests(lsc_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
