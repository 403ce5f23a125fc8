add_library(semvtr_drone
  src/vehicle.cpp
)
target_include_directories(semvtr_drone PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(semvtr_drone PUBLIC semvtr_core opencv_core)
semvtr_options(semvtr_drone)
