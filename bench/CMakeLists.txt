# benchmarks are added per component

add_executable(detector_bench detector_bench.cpp)
target_link_libraries(detector_bench PRIVATE semvtr_detector opencv_imgcodecs benchmark::benchmark)
target_compile_definitions(detector_bench PRIVATE SEMVTR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
semvtr_options(detector_bench)

add_executable(storage_bench storage_bench.cpp)
target_link_libraries(storage_bench PRIVATE semvtr_storage benchmark::benchmark)
semvtr_options(storage_bench)
