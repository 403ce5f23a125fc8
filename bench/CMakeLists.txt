# benchmarks are added per component

add_executable(matcher_bench matcher_bench.cpp)
target_link_libraries(matcher_bench PRIVATE semvtr_core benchmark::benchmark)
target_include_directories(matcher_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/core ${PROJECT_SOURCE_DIR}/core/src)
semvtr_options(matcher_bench)

add_executable(storage_bench storage_bench.cpp)
target_link_libraries(storage_bench PRIVATE semvtr_storage benchmark::benchmark)
semvtr_options(storage_bench)

add_executable(flight_bench flight_bench.cpp)
target_link_libraries(flight_bench PRIVATE semvtr_storage benchmark::benchmark)
semvtr_options(flight_bench)

add_executable(detector_bench detector_bench.cpp)
target_link_libraries(detector_bench PRIVATE semvtr_detector opencv_dnn opencv_imgcodecs opencv_imgproc benchmark::benchmark)
target_include_directories(detector_bench PRIVATE ${PROJECT_SOURCE_DIR}/detector/src)
target_compile_definitions(detector_bench PRIVATE SEMVTR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
semvtr_options(detector_bench)

add_library(semvtr_server_harness STATIC server_harness.cpp)
target_link_libraries(semvtr_server_harness PUBLIC semvtr_server Boost::headers Threads::Threads)
semvtr_options(semvtr_server_harness)

add_executable(server_bench server_bench.cpp)
target_link_libraries(server_bench PRIVATE semvtr_server_harness)
semvtr_options(server_bench)

# Hours of teach and repeat with observers (docs/benchmarks.md, "Soak"); not run by CI.
add_executable(soak_bench soak_bench.cpp)
target_link_libraries(soak_bench PRIVATE semvtr_server_harness)
semvtr_options(soak_bench)

add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE semvtr_drone benchmark::benchmark)
target_compile_definitions(render_bench PRIVATE SEMVTR_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
semvtr_options(render_bench)

# SSD on the fake Bebop's H.264 video against the raw render (not a timing: a table of counts).
add_executable(video_detections video_detections.cpp)
target_link_libraries(video_detections PRIVATE semvtr_bebop semvtr_detector)
target_include_directories(video_detections PRIVATE ${PROJECT_SOURCE_DIR}/drone/src ${PROJECT_SOURCE_DIR}/detector/src)
semvtr_options(video_detections)

# The detector on one world's render against another light's at the same poses (counts, not a timing).
add_executable(lighting_detections lighting_detections.cpp)
target_link_libraries(lighting_detections PRIVATE semvtr_drone semvtr_detector nlohmann_json::nlohmann_json opencv_imgcodecs)
target_include_directories(lighting_detections PRIVATE ${PROJECT_SOURCE_DIR}/detector/src)
semvtr_options(lighting_detections)

# Time to the first picture when the driver joins the fake's video under way (intra refresh or IDR).
add_executable(video_first_picture video_first_picture.cpp)
target_link_libraries(video_first_picture PRIVATE semvtr_bebop)
semvtr_options(video_first_picture)
