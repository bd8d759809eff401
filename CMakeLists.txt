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
# Unity batches of 8 sources for the layers and the CLI: half the compile CPU of a fresh
# build (CI), more to recompile after one edit (development). The tests stay one source
# per object: their helpers repeat names file by file.
option(GALLOP_UNITY "Compile the library layers and the CLI in unity batches" OFF)
if(GALLOP_UNITY)
  # In a batch every source but the first is an included file, so GCC flags its
  # anonymous-namespace types in templates as if they came from a header.
  add_compile_options(-Wno-subobject-linkage)
endif()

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

# One static library per layer (architecture.md), each linking only the layers below it.
# A layer's headers are reachable only through a staged include root of its own
# (build/layers/<layer>/gallop/<layer> -> include/gallop/<layer>), which reaches a
# target only through the layers it links: an upward #include is a build error
# (CTest: layering_upward_include_fails).
function(gallop_layer layer)
  cmake_parse_arguments(L "" "" "DEPENDS" ${ARGN})
  set(root ${CMAKE_BINARY_DIR}/layers/${layer})
  file(MAKE_DIRECTORY ${root}/gallop)
  if(NOT EXISTS ${root}/gallop/${layer})
    file(CREATE_LINK ${CMAKE_SOURCE_DIR}/include/gallop/${layer} ${root}/gallop/${layer} SYMBOLIC)
  endif()
  # Recursive: a layer may keep its parts in subfolders (engine/rigid/, engine/compliant/ ...).
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${layer}/*.cpp)
  add_library(gallop_${layer} STATIC ${sources})
  if(GALLOP_UNITY)
    set_target_properties(gallop_${layer} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
  target_include_directories(gallop_${layer} PUBLIC ${root})
  target_link_libraries(gallop_${layer} PUBLIC ${L_DEPENDS})
endfunction()

gallop_layer(design   DEPENDS tomlplusplus::tomlplusplus)
gallop_layer(beam     DEPENDS gallop_design Eigen3::Eigen)
gallop_layer(motion   DEPENDS gallop_beam)
gallop_layer(engine   DEPENDS gallop_motion Boost::headers)
gallop_layer(analysis DEPENDS gallop_engine)
gallop_layer(sweep    DEPENDS gallop_analysis TBB::tbb Threads::Threads)
# Benchmarks sit at the top, beside the CLI: they time every layer.
gallop_layer(bench    DEPENDS gallop_sweep)

file(GLOB_RECURSE GALLOP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.cpp)
# The version every output records (provenance.hpp): `git describe --always --dirty`
# at build time, the project version without git.
set(GALLOP_VERSION_CPP ${CMAKE_BINARY_DIR}/generated/gallop_version.cpp)
add_custom_target(gallop_version_stamp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${GALLOP_VERSION_CPP}
          -DPROJECT_VERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/gallop_version.cmake
  BYPRODUCTS ${GALLOP_VERSION_CPP}
  COMMENT "gallop version (git describe)" VERBATIM)
add_executable(gallop ${GALLOP_CLI_SOURCES} ${GALLOP_VERSION_CPP})
if(GALLOP_UNITY)
  set_target_properties(gallop PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
endif()
add_dependencies(gallop gallop_version_stamp)
target_include_directories(gallop PRIVATE ${CMAKE_SOURCE_DIR}/src/cli)
target_compile_definitions(gallop PRIVATE GALLOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(gallop PRIVATE gallop_bench CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(gallop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(GALLOP_TESTS)
  # Catch2 v3 (Debian 13) or v2 (Debian 12): tests/catch_compat.hpp spells both.
  find_package(Catch2 3 QUIET)
  if(Catch2_FOUND)
    set(GALLOP_CATCH2_V3 ON)
  else()
    find_package(Catch2 2 REQUIRED)
  endif()
  include(CTest)
  include(Catch)
  file(GLOB GALLOP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
  # catch_discover_tests keeps test names in a CMake list: a ';' in a name splits it, and the
  # piece matches no test case, which Catch2 reports as a pass. Refuse such names.
  foreach(src ${GALLOP_TEST_SOURCES})
    file(STRINGS ${src} bad REGEX "TEST_CASE\\(\"[^\"]*;")
    if(bad)
      message(FATAL_ERROR "${src}: a TEST_CASE name with ';' would never run under CTest: ${bad}")
    endif()
  endforeach()
  add_executable(gallop_tests ${GALLOP_TEST_SOURCES})
  target_link_libraries(gallop_tests PRIVATE gallop_bench Catch2::Catch2 nlohmann_json::nlohmann_json)
  if(GALLOP_CATCH2_V3)
    target_compile_definitions(gallop_tests PRIVATE GALLOP_CATCH2_V3)
  endif()
  target_compile_definitions(gallop_tests PRIVATE
    GALLOP_BINARY="$<TARGET_FILE:gallop>"
    GALLOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    GALLOP_CMAKE_COMMAND="${CMAKE_COMMAND}"
    GALLOP_PROJECT_VERSION="${PROJECT_VERSION}")
  add_dependencies(gallop_tests gallop)
  # The sanitizer job checks the library, which keeps its -O1; the tests' own code is set-up
  # and assertions, and at -O0 it compiles in half the time (CI stays well under 20 min).
  if(GALLOP_SANITIZE)
    target_compile_options(gallop_tests PRIVATE -O0)
  endif()
  catch_discover_tests(gallop_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  # Layering is enforced by the build: the same probe build against gallop_engine fails
  # on an analysis header and succeeds on its own and lower layers' headers.
  # The engine's subfolders (laws/, rigid/) are probed the same way.
  foreach(probe engine engine_laws engine_rigid)
    add_library(layering_${probe}_upward_probe OBJECT EXCLUDE_FROM_ALL tests/layering/${probe}_includes_analysis.cpp)
    target_link_libraries(layering_${probe}_upward_probe PRIVATE gallop_engine)
    set(name layering_${probe}_upward_include_fails)
    if(probe STREQUAL engine)
      set(name layering_upward_include_fails)
    endif()
    add_test(NAME ${name}
             COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target layering_${probe}_upward_probe)
    set_tests_properties(${name} PROPERTIES
      PASS_REGULAR_EXPRESSION "gallop/analysis/simulate.hpp: No such file" RESOURCE_LOCK layering_build)
  endforeach()
  add_library(layering_downward_probe OBJECT EXCLUDE_FROM_ALL tests/layering/engine_includes_motion.cpp)
  target_link_libraries(layering_downward_probe PRIVATE gallop_engine)
  add_test(NAME layering_downward_include_builds
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target layering_downward_probe)
  set_tests_properties(layering_downward_include_builds PROPERTIES RESOURCE_LOCK layering_build)
  # The shipped known stable points (results/known_stable_points.csv) must all pass.
  add_test(NAME gallop_regress_known_stable_points COMMAND gallop regress
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  # The numbers README.md, results/ and docs/ quote are the shipped results' (issue 14), every
  # table row of README.md, results/README.md, results/speed/ and results/friction/ is checked,
  # and every relative Markdown link resolves (issue 28).
  add_test(NAME readme_numbers COMMAND ${CMAKE_SOURCE_DIR}/tools/plot check-readme-numbers --root ${CMAKE_SOURCE_DIR})
  set_tests_properties(readme_numbers PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 30)
  # results/thesis/README.md's rows that need no simulation (frequencies, amplitudes),
  # recomputed by this build's gallop: the table must not drift from the code (issue 27).
  add_test(NAME thesis_table COMMAND ${CMAKE_SOURCE_DIR}/tools/plot thesis-table --fast
           --check ${CMAKE_SOURCE_DIR}/results/thesis/README.md)
  set_tests_properties(thesis_table PROPERTIES ENVIRONMENT "GALLOP=$<TARGET_FILE:gallop>" TIMEOUT 60)
  # tools/sweep_slurm.sh on a real single-node Slurm it starts itself (needs root, slurm-wlm
  # and munge; else skipped). Serial: the requeue lands mid-run and it wants both CPUs. Not
  # in the sanitizer build: it tests the script and Slurm, which that build does not change.
  if(NOT GALLOP_SANITIZE)
    add_test(NAME slurm_real_cluster COMMAND ${CMAKE_SOURCE_DIR}/tests/slurm_cluster.sh $<TARGET_FILE:gallop>)
    set_tests_properties(slurm_real_cluster PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)
  endif()
endif()
