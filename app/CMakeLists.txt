# The experiment runner, a library so that tests can drive it.
add_library(semvtr_experiment
  experiment/change_truth.cpp
  experiment/detector_feed.cpp
  experiment/detector_schedule.cpp
  experiment/experiment.cpp
  experiment/frame_pool.cpp
  experiment/outputs.cpp
  experiment/progress.cpp
  experiment/sequence.cpp
  experiment/worlds.cpp
  experiment/worlds_report.cpp
)
target_include_directories(semvtr_experiment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(semvtr_experiment PUBLIC semvtr_core semvtr_drone semvtr_detector semvtr_storage PRIVATE opencv_imgproc opencv_imgcodecs Threads::Threads)
semvtr_options(semvtr_experiment)
target_compile_definitions(semvtr_experiment PRIVATE SEMVTR_VERSION="${PROJECT_VERSION}")

add_executable(semvtr
  main.cpp
  experiment_command.cpp
  detect_command.cpp
  fake_bebop_command.cpp
  flight_command.cpp
  route_command.cpp
  frame_source.cpp
  options.cpp
  replay_command.cpp
  serve_command.cpp
  world_command.cpp
)
target_link_libraries(semvtr PRIVATE semvtr_core semvtr_datafiles semvtr_experiment)
target_link_libraries(semvtr PRIVATE semvtr_detector semvtr_storage opencv_imgcodecs opencv_videoio)
target_link_libraries(semvtr PRIVATE semvtr_bebop)
semvtr_options(semvtr)
target_link_libraries(semvtr PRIVATE semvtr_server semvtr_bebop)
