cmake_minimum_required(VERSION 3.20)
project(gallop VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GALLOP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GALLOP_TESTS "Build the Catch2 test suite" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(boost_headers REQUIRED CONFIG)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)
if(GALLOP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# The library: every layer below the CLI. New source files are picked up by the glob.
file(GLOB_RECURSE GALLOP_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/src/design/*.cpp
  ${CMAKE_SOURCE_DIR}/src/beam/*.cpp
  ${CMAKE_SOURCE_DIR}/src/motion/*.cpp
  ${CMAKE_SOURCE_DIR}/src/engine/*.cpp
  ${CMAKE_SOURCE_DIR}/src/analysis/*.cpp
  ${CMAKE_SOURCE_DIR}/src/sweep/*.cpp)
add_library(gallop_core STATIC ${GALLOP_CORE_SOURCES})
target_include_directories(gallop_core PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(gallop_core PUBLIC Eigen3::Eigen Boost::headers TBB::tbb
  tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json Threads::Threads)

file(GLOB_RECURSE GALLOP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.cpp)
add_executable(gallop ${GALLOP_CLI_SOURCES})
target_link_libraries(gallop PRIVATE gallop_core CLI11::CLI11)
set_target_properties(gallop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(GALLOP_TESTS)
  find_package(Catch2 2 REQUIRED)
  include(CTest)
  include(Catch)
  file(GLOB GALLOP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
  add_executable(gallop_tests ${GALLOP_TEST_SOURCES})
  target_link_libraries(gallop_tests PRIVATE gallop_core Catch2::Catch2)
  target_compile_definitions(gallop_tests PRIVATE
    GALLOP_BINARY="$<TARGET_FILE:gallop>"
    GALLOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(gallop_tests gallop)
  catch_discover_tests(gallop_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  # The shipped known stable points (results/known_stable_points.csv) must all pass.
  add_test(NAME gallop_regress_known_stable_points COMMAND gallop regress
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
endif()
