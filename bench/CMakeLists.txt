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

# SSD on the fake Bebop's H.264 video against the raw render (not a timing: a table of counts).
add_executable(video_detections video_detections.cpp)
target_link_libraries(video_detections PRIVATE semvtr_bebop semvtr_detector)
target_include_directories(video_detections PRIVATE ${PROJECT_SOURCE_DIR}/drone/src ${PROJECT_SOURCE_DIR}/detector/src)
semvtr_options(video_detections)
