add_library(semvtr_core
  src/types.cpp
  src/coco.cpp
  src/json_reader.cpp
  src/config.cpp
  src/assignment.cpp
  src/one_to_one.cpp
  src/similarity.cpp
  src/flicker_filter.cpp
  src/label_vote.cpp
  src/scene_index.cpp
  src/experience.cpp
  src/experience_index.cpp
  src/line_search.cpp
  src/sequence_matcher.cpp
  src/camera_geometry.cpp
  src/lateral_offset.cpp
  src/funnel_controller.cpp
  src/odometer.cpp
  src/compass_bias.cpp
  src/end_trend.cpp
  src/mission.cpp
  src/route_audit.cpp
  src/change_report.cpp
)
target_include_directories(semvtr_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(semvtr_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
semvtr_options(semvtr_core)
