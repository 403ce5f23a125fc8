cmake_minimum_required(VERSION 3.25)
project(semvtr VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SEMVTR_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SEMVTR_TSAN "Build with ThreadSanitizer" OFF)
option(SEMVTR_BUILD_FUZZ "Build the libFuzzer harnesses (clang only: the fuzz preset)" OFF)
option(SEMVTR_BUILD_TESTS "Build the Catch2 test suites" ON)
option(SEMVTR_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SEMVTR_WERROR "Warnings are errors (the ci preset; off for users' builds)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio dnn)

if(SEMVTR_BUILD_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SEMVTR_BUILD_FUZZ needs clang++ (libFuzzer): use cmake --preset fuzz")
endif()
if(SEMVTR_TSAN AND (SEMVTR_SANITIZE OR SEMVTR_BUILD_FUZZ))
  message(FATAL_ERROR "ThreadSanitizer cannot be combined with AddressSanitizer")
endif()

include(cmake/semvtr_target.cmake)

add_subdirectory(core)
add_subdirectory(datafiles)
add_subdirectory(storage)
add_subdirectory(drone)
add_subdirectory(detector)
add_subdirectory(server)
add_subdirectory(app)

include(cmake/semvtr_install.cmake)

if(SEMVTR_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  include(CTest)
  include(Catch)
  add_subdirectory(tests)
endif()

# The fuzz harnesses: libFuzzer programs (SEMVTR_BUILD_FUZZ) and/or the ctest smoke (tests).
if(SEMVTR_BUILD_FUZZ OR SEMVTR_BUILD_TESTS)
  add_subdirectory(fuzz)
endif()

if(SEMVTR_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
