# benchmarks are added per component

add_executable(matcher_bench matcher_bench.cpp)
target_link_libraries(matcher_bench PRIVATE semvtr_core benchmark::benchmark)
target_include_directories(matcher_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/core ${PROJECT_SOURCE_DIR}/core/src)
semvtr_options(matcher_bench)

add_executable(storage_bench storage_bench.cpp)
target_link_libraries(storage_bench PRIVATE semvtr_storage benchmark::benchmark)
semvtr_options(storage_bench)

add_executable(detector_bench detector_bench.cpp)
target_link_libraries(detector_bench PRIVATE semvtr_detector opencv_imgcodecs benchmark::benchmark)
target_compile_definitions(detector_bench PRIVATE SEMVTR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
semvtr_options(detector_bench)

add_executable(server_bench server_bench.cpp)
target_link_libraries(server_bench PRIVATE semvtr_server Boost::headers Threads::Threads)
semvtr_options(server_bench)

add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE semvtr_drone benchmark::benchmark)
target_compile_definitions(render_bench PRIVATE SEMVTR_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
semvtr_options(render_bench)
