# Object detectors through OpenCV DNN. Only opencv_detector.cpp includes the DNN header.
add_library(semvtr_detector
  src/detector_config.cpp
  src/mission_filter.cpp
  src/labels.cpp
  src/decode.cpp
  src/tile.cpp
  src/preprocess.cpp
  src/opencv_detector.cpp
  src/stats.cpp
  src/async_detector.cpp
)
target_include_directories(semvtr_detector
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(semvtr_detector
  PUBLIC semvtr_core opencv_core Threads::Threads
  PRIVATE opencv_dnn opencv_imgproc)
semvtr_options(semvtr_detector)
