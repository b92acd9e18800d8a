cmake_minimum_required(VERSION 3.18)
project(meshlm LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra)
# CI builds with warnings as errors (.ci/run); a user's build does not stop
# at a new compiler's new warning.
option(MESHLM_WERROR "Treat compiler warnings as errors" OFF)
if(MESHLM_WERROR)
  add_compile_options(-Werror)
endif()
# `make test-sanitize`: the test suite under AddressSanitizer and UBSan.
option(MESHLM_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(MESHLM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

option(MESHLM_FUZZ "Build libFuzzer targets (needs clang)" OFF)
if(MESHLM_FUZZ)
  # Instrument the libraries too, or the fuzzer sees no coverage inside them.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(assimp REQUIRED)
# OpenVDB's own FindOpenVDB wants Boost.Iostreams for features meshlm does
# not use; its library and TBB are all it needs here.
find_library(OPENVDB_LIBRARY openvdb REQUIRED)
find_package(TBB REQUIRED)
# Reading grid values instantiates OpenVDB's half-float tables, from Imath
# (libimath-dev, a dependency of libopenvdb-dev).
find_package(Imath REQUIRED)
add_library(meshlm_openvdb INTERFACE)
target_link_libraries(meshlm_openvdb INTERFACE ${OPENVDB_LIBRARY} TBB::tbb Imath::Imath)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
# Imported targets are directory-scoped: found here so that every folder sees them.
find_package(Torch REQUIRED)

include(CTest)  # BUILD_TESTING, on by default

add_subdirectory(core)
add_subdirectory(data)
add_subdirectory(model)
add_subdirectory(trainer)
add_subdirectory(eval)
add_subdirectory(sweep)
add_subdirectory(apps)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
add_subdirectory(bench)
add_subdirectory(fuzz)
