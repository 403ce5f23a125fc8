add_executable(semvtr
  main.cpp
  detect_command.cpp
  fake_bebop_command.cpp
)
target_link_libraries(semvtr PRIVATE semvtr_core)
target_link_libraries(semvtr PRIVATE semvtr_detector opencv_imgcodecs)
target_link_libraries(semvtr PRIVATE semvtr_bebop)
semvtr_options(semvtr)
