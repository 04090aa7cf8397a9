cmake_minimum_required(VERSION 3.20)
project(lbdem VERSION 0.1.0 LANGUAGES C CXX)

# Release unless told otherwise: the solver is a number cruncher and Debug is for tests.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LBDEM_NATIVE "Compile for the host CPU (-march=native)" ON)
option(LBDEM_BUILD_TESTS "Build the test suite" ON)
option(LBDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LBDEM_FUZZ "Build the libFuzzer targets of tests/fuzz (Clang only; ctest label fuzz)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

find_package(MPI REQUIRED COMPONENTS CXX C)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 REQUIRED NO_MODULE)
set(HDF5_PREFER_PARALLEL ON)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "lbdem needs the parallel (Open MPI) build of HDF5: install libhdf5-openmpi-dev")
endif()
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML IOParallelXML ParallelMPI)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(LIGGGHTS REQUIRED)

# Compile options shared by every lbdem target (never global CMAKE_CXX_FLAGS).
add_library(lbdem_options INTERFACE)
target_compile_features(lbdem_options INTERFACE cxx_std_17)
target_compile_options(lbdem_options INTERFACE -Wall -Wextra -Wpedantic)
if(LBDEM_NATIVE)
  target_compile_options(lbdem_options INTERFACE $<$<CONFIG:Release,RelWithDebInfo>:-march=native>)
  # Whether -march=native takes the kernels' AVX-512 path (lbm/CMakeLists.txt); only the
  # configurations given -march=native do.
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS -march=native)
  check_cxx_source_compiles("#ifndef __AVX512F__\n#error no AVX-512\n#endif\nint main() {}"
                            LBDEM_NATIVE_AVX512)
  unset(CMAKE_REQUIRED_FLAGS)
endif()
if(LBDEM_SANITIZE)
  target_compile_options(lbdem_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(lbdem_options INTERFACE -fsanitize=address,undefined)
endif()
if(LBDEM_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LBDEM_FUZZ=ON needs Clang's libFuzzer (-fsanitize=fuzzer): configure with "
                      "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ (Debian: clang, libclang-rt-14-dev)")
endif()

add_subdirectory(lbm)
add_subdirectory(coupling)

if(LBDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
