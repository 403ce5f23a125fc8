# Worlds compiled into the library, so that the product needs no world file at run time: each
# drone/worlds/<name>.json becomes a raw string literal in a generated source.
set(SEMVTR_BUILTIN_WORLDS sfu-arena)
set(SEMVTR_BUILTIN_WORLD_ENTRIES "")
foreach(world IN LISTS SEMVTR_BUILTIN_WORLDS)
  set(world_file ${CMAKE_CURRENT_SOURCE_DIR}/worlds/${world}.json)
  file(READ ${world_file} world_text)
  string(APPEND SEMVTR_BUILTIN_WORLD_ENTRIES
    "    {\"${world}\", R\"semvtr_world(${world_text})semvtr_world\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${world_file})
endforeach()
configure_file(src/builtin_worlds.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_worlds.cpp @ONLY)

add_library(semvtr_drone
  src/vehicle.cpp
  src/world.cpp
  src/world_json.cpp
  src/world_generator.cpp
  src/world_drift.cpp
  src/generator/catalogue.cpp
  src/generator/placement.cpp
  src/generator/indoor_layouts.cpp
  src/generator/large_layouts.cpp
  src/builtin_world.cpp
  src/geometry.cpp
  src/simulator.cpp
  src/sim_detector.cpp
  src/render.cpp
  src/picture.cpp
  src/picture_render.cpp
  src/teach_path.cpp
  src/repeat_start.cpp
  src/simulated_drone.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_worlds.cpp
)
target_include_directories(semvtr_drone PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(semvtr_drone PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(semvtr_drone PUBLIC semvtr_core opencv_core PRIVATE opencv_imgproc opencv_imgcodecs Threads::Threads)
semvtr_options(semvtr_drone)

# The Bebop 2 driver and the fake Bebop (ARSDK3 over UDP, video as RTP/H.264): a target of its
# own so that the simulator builds without Boost.Asio or FFmpeg.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SEMVTR_FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavutil libswscale)
add_library(semvtr_bebop
  src/bebop/frame.cpp
  src/bebop/command.cpp
  src/bebop/messages.cpp
  src/bebop/airframe.cpp
  src/bebop/speed_loop.cpp
  src/bebop/events.cpp
  src/bebop/network.cpp
  src/bebop/handshake.cpp
  src/bebop/bebop_config.cpp
  src/bebop/bebop_link.cpp
  src/bebop/rtp.cpp
  src/bebop/video_receiver.cpp
  src/bebop/detail/h264_codec.cpp
  src/bebop/detail/h264_nal.cpp
  src/bebop/fake_bebop.cpp
)
target_include_directories(semvtr_bebop PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(semvtr_bebop PUBLIC semvtr_drone
  PRIVATE Boost::headers Threads::Threads nlohmann_json::nlohmann_json opencv_imgproc
  PkgConfig::SEMVTR_FFMPEG)
semvtr_options(semvtr_bebop)
