# server: the operator server (Boost.Beast). Beast stays in the session TUs
# (listener, http_session, websocket_session, mjpeg_session, server).
add_library(semvtr_server
  src/hub.cpp
  src/teach_recording.cpp
  src/flight_recording.cpp
  src/experience_recording.cpp
  src/mission_orders.cpp
  src/mission_runner.cpp
  src/pipeline.cpp
  src/server.cpp
  src/listener.cpp
  src/http_session.cpp
  src/websocket_session.cpp
  src/mjpeg_session.cpp
  src/detail/api.cpp
  src/detail/api_errors.cpp
  src/detail/api_flights.cpp
  src/detail/api_routes.cpp
  src/detail/connection_pools.cpp
  src/detail/guard.cpp
  src/detail/jpeg.cpp
  src/detail/live_streams.cpp
  src/detail/openapi.cpp
  src/detail/route_recorder.cpp
  src/detail/static_files.cpp
  src/detail/tokens.cpp
  src/detail/video_encoder.cpp
  src/detail/wire_codec.cpp
)
target_include_directories(semvtr_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(semvtr_server
  PUBLIC semvtr_core semvtr_storage semvtr_drone nlohmann_json::nlohmann_json
  PRIVATE semvtr_datafiles Boost::headers Threads::Threads opencv_imgproc opencv_imgcodecs)
target_compile_definitions(semvtr_server PRIVATE
  SEMVTR_VERSION="${PROJECT_VERSION}")
semvtr_options(semvtr_server)
