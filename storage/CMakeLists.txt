# The flat-file route store: manifests (JSON) and append-only keyframe records.
add_library(semvtr_storage
  src/data_dir_lock.cpp
  src/durable_file.cpp
  src/experience_store.cpp
  src/flight.cpp
  src/flight_reader.cpp
  src/flight_recorder.cpp
  src/flight_changes.cpp
  src/flight_replay.cpp
  src/flight_store.cpp
  src/flight_timeline.cpp
  src/keyframe_codec.cpp
  src/recovery.cpp
  src/route_id.cpp
  src/route_store.cpp
  src/detail/file_io.cpp
  src/detail/file_route_writer.cpp
  src/detail/flight_codec.cpp
  src/detail/flight_records.cpp
  src/detail/flight_summaries.cpp
  src/detail/keyframe_file.cpp
  src/detail/manifest_json.cpp
  src/detail/record_numbers.cpp
  src/detail/route_layout.cpp
)
target_include_directories(semvtr_storage
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(semvtr_storage PUBLIC semvtr_core nlohmann_json::nlohmann_json)
semvtr_options(semvtr_storage)
