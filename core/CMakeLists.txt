add_library(semvtr_core
  src/types.cpp
  src/coco.cpp
  src/config.cpp
)
target_include_directories(semvtr_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(semvtr_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
semvtr_options(semvtr_core)
