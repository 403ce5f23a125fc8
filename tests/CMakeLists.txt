# One Catch2 main, compiled once, shared by every test program.
add_library(semvtr_catch_main OBJECT catch_main.cpp)
target_link_libraries(semvtr_catch_main PUBLIC Catch2::Catch2)
# Instrumented like the tests: its inline library code (shared_ptr's reference counts) may be the
# copy the linker keeps for the whole program, and an uninstrumented one hides them from TSan.
semvtr_options(semvtr_catch_main)

# semvtr_test(NAME SOURCES... LIBS lib... [PROPERTIES ctest properties...]): a test program whose
# cases ctest runs one by one.
function(semvtr_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:semvtr_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    SEMVTR_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    SEMVTR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  semvtr_options(${name})
  # -w NoTests: a ctest entry that matches no case fails instead of passing with nothing run (a
  # ';' in a case's name splits it into two such entries: CMake reads the list of names).
  set(properties)
  if(T_PROPERTIES)
    set(properties PROPERTIES ${T_PROPERTIES})
  endif()
  catch_discover_tests(${name} TEST_PREFIX "${name}: " EXTRA_ARGS -w NoTests ${properties})
endfunction()

semvtr_test(core_tests
  SOURCES core/json_reader_test.cpp core/config_test.cpp core/similarity_test.cpp core/sequence_matcher_test.cpp
          core/line_search_test.cpp core/scene_index_test.cpp
          core/funnel_controller_test.cpp core/lateral_offset_test.cpp core/look_alikes_test.cpp core/mission_test.cpp
          core/flicker_filter_test.cpp core/label_vote_test.cpp core/experience_test.cpp core/route_audit_test.cpp core/odometer_test.cpp core/compass_bias_test.cpp
          core/change_report_test.cpp core/end_trend_test.cpp
          core/blind_end_test.cpp
  LIBS semvtr_core)
target_include_directories(core_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)

semvtr_test(sim_tests
  SOURCES sim/world_test.cpp sim/simulator_test.cpp sim/teach_path_test.cpp
          sim/simulated_drone_test.cpp sim/world_generator_test.cpp sim/world_drift_test.cpp
          sim/picture_world_test.cpp sim/render_test.cpp
  LIBS semvtr_drone nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc)

semvtr_test(bebop_tests
  SOURCES bebop/protocol_test.cpp bebop/xml_ids_test.cpp bebop/link_test.cpp
    bebop/video_test.cpp bebop/handshake_test.cpp bebop/fake_bebop_test.cpp
    bebop/start_up_test.cpp bebop/reconnect_test.cpp bebop/h264_refresh_test.cpp bebop/airframe_test.cpp
    bebop/speed_loop_test.cpp bebop/speed_loop_link_test.cpp
  LIBS semvtr_bebop Boost::headers opencv_core opencv_imgproc)
target_include_directories(bebop_tests PRIVATE ${PROJECT_SOURCE_DIR}/drone/src)  # the codec in detail/

semvtr_test(datafiles_tests
  SOURCES datafiles/data_files_test.cpp
  LIBS semvtr_datafiles)

semvtr_test(storage_tests
  SOURCES storage/store_fixtures.cpp storage/keyframe_codec_test.cpp storage/route_store_test.cpp
          storage/recovery_test.cpp storage/recover_test.cpp storage/lock_test.cpp
          storage/durable_file_test.cpp storage/flight_test.cpp storage/flight_changes_test.cpp
          storage/experience_store_test.cpp
  LIBS semvtr_storage)

# kill -9 of a real `semvtr serve` mid-teach, then a restart (the store reads what is on disk).
semvtr_test(crash_tests
  SOURCES storage/crash_recovery_test.cpp
  LIBS semvtr_storage)
target_compile_definitions(crash_tests PRIVATE SEMVTR_BINARY="$<TARGET_FILE:semvtr>")
add_dependencies(crash_tests semvtr)

# The experiment runner with a real detector in the loop: its timing model, a fake detector, the
# progress line.
semvtr_test(experiment_detector_tests
  SOURCES app/detector_schedule_test.cpp app/real_detector_test.cpp app/progress_test.cpp app/change_truth_test.cpp
  LIBS semvtr_experiment nlohmann_json::nlohmann_json)

# The real CNN in the experiment loop: seconds of network time a case (`ctest -LE slow` skips it).
semvtr_test(experiment_cnn_tests
  SOURCES app/ssd_experiment_test.cpp
  LIBS semvtr_experiment
  PROPERTIES LABELS slow)

semvtr_test(detector_tests
  SOURCES detector/decode_test.cpp detector/config_test.cpp detector/yolo_test.cpp
          detector/photos_test.cpp detector/ssd_graphs_test.cpp detector/async_detector_test.cpp
          detector/tile_test.cpp detector/preprocess_test.cpp
  LIBS semvtr_detector opencv_dnn opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
target_include_directories(detector_tests PRIVATE ${PROJECT_SOURCE_DIR}/detector/src)

semvtr_test(detector_cli_tests
  SOURCES detector/route_frames_test.cpp
  LIBS semvtr_storage opencv_imgcodecs opencv_videoio nlohmann_json::nlohmann_json)
target_compile_definitions(detector_cli_tests PRIVATE SEMVTR_BINARY="$<TARGET_FILE:semvtr>")
add_dependencies(detector_cli_tests semvtr)

# Every Catch2 case of every semvtr_test program is a ctest test (scripts/check_test_discovery.py).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME test_discovery
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_test_discovery.py ${PROJECT_BINARY_DIR} ${CMAKE_CTEST_COMMAND})
endif()

# The browser console's tests (tests/web/run.mjs, npm packages from tests/web/setup.sh): against
# the mock server, and end to end against `semvtr serve` in the simulator. Only where node and
# chromium are installed; exit code 77 means skipped.
find_program(SEMVTR_NODE node)
find_program(SEMVTR_CHROMIUM chromium)
if(SEMVTR_NODE AND SEMVTR_CHROMIUM)
  add_test(NAME web_console
    COMMAND ${SEMVTR_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/run.mjs $<TARGET_FILE:semvtr>)
  set_tests_properties(web_console PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 1200 RUN_SERIAL TRUE)
  # The console while `semvtr fake-bebop` goes and comes back (tests/web/link.mjs; free ports).
  add_test(NAME web_bebop_link
    COMMAND ${SEMVTR_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/link.mjs $<TARGET_FILE:semvtr>)
  set_tests_properties(web_bebop_link PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
# eslint over web/js and tests/web (eslint.config.mjs, scripts/lint_web.sh); skipped (77) where
# tests/web/setup.sh has not installed it. About 4 s.
if(SEMVTR_NODE)
  add_test(NAME web_lint COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/lint_web.sh)
  set_tests_properties(web_lint PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()

# An independent client flies the fake: hybridgroup's node-bebop from npm (tests/bebop/node_client,
# installed by its setup.sh, here as the fixture). node-bebop hardcodes the drone's ports (it
# sends to UDP 54321 and listens on 43210) and the fake is on 44444 / 54321 / 5004-5005: one at a
# time. The second run has the fake listen elsewhere and must fail as node-bebop's commands get lost.
if(SEMVTR_NODE)
  set(SEMVTR_NODE_CLIENT ${CMAKE_CURRENT_SOURCE_DIR}/bebop/node_client)
  add_test(NAME node_bebop_setup COMMAND bash ${SEMVTR_NODE_CLIENT}/setup.sh)
  set_tests_properties(node_bebop_setup PROPERTIES FIXTURES_SETUP node_bebop TIMEOUT 300)
  add_test(NAME node_bebop_flight
    COMMAND ${SEMVTR_NODE} ${SEMVTR_NODE_CLIENT}/flight.mjs $<TARGET_FILE:semvtr>)
  add_test(NAME node_bebop_flight_fails_off_54321
    COMMAND ${SEMVTR_NODE} ${SEMVTR_NODE_CLIENT}/flight.mjs $<TARGET_FILE:semvtr> --c2d-port 54322)
  set_tests_properties(node_bebop_flight node_bebop_flight_fails_off_54321 PROPERTIES
    FIXTURES_REQUIRED node_bebop RESOURCE_LOCK bebop_fixed_ports RUN_SERIAL TRUE SKIP_RETURN_CODE 77 TIMEOUT 60)
  set_tests_properties(node_bebop_flight_fails_off_54321 PROPERTIES
    PASS_REGULAR_EXPRESSION "node-bebop flight FAILED: the fake never answered AllStates")
endif()

# The operator server over real sockets on 127.0.0.1 (Beast only in tests/server/client.cpp).
semvtr_test(server_tests
  SOURCES server/support.cpp server/client.cpp server/child_process.cpp server/api_test.cpp server/stream_test.cpp
          server/mission_test.cpp server/bebop_e2e_test.cpp server/detector_telemetry_test.cpp
          server/connection_test.cpp server/boundary_test.cpp
          server/route_recorder_test.cpp server/fault_test.cpp server/teach_start_test.cpp
          server/api_dispatch_test.cpp server/audit_test.cpp server/flights_test.cpp server/experiences_test.cpp
  LIBS semvtr_server semvtr_bebop semvtr_detector Boost::headers Threads::Threads opencv_core)
# boundary_test runs the io loop of server/src/detail directly.
target_include_directories(server_tests PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
# The full-disk test runs a real `semvtr serve` under a file-size limit.
target_compile_definitions(server_tests PRIVATE SEMVTR_BINARY="$<TARGET_FILE:semvtr>")
add_dependencies(server_tests semvtr)

# The full stack as a user runs it: `semvtr fake-bebop` and `semvtr serve --drone bebop --model ssd`
# as processes on 127.0.0.1, taught by sticks and repeated (minutes of CPU on both cores: serial).
# ctest -L fullstack runs it alone.
semvtr_test(fullstack_tests
  SOURCES server/fullstack_test.cpp server/support.cpp server/client.cpp server/child_process.cpp
  LIBS semvtr_server Boost::headers Threads::Threads opencv_core
  PROPERTIES LABELS fullstack RUN_SERIAL TRUE TIMEOUT 1200)
target_compile_definitions(fullstack_tests PRIVATE SEMVTR_BINARY="$<TARGET_FILE:semvtr>")
add_dependencies(fullstack_tests semvtr)

semvtr_test(experiment_tests
  SOURCES app/experiment_test.cpp app/lateral_estimate_test.cpp app/worlds_test.cpp app/replay_test.cpp
          app/sequence_test.cpp
  LIBS semvtr_experiment)
# replay_test.cpp also runs `semvtr replay` for its exit codes.
target_compile_definitions(experiment_tests PRIVATE SEMVTR_BINARY="$<TARGET_FILE:semvtr>")
add_dependencies(experiment_tests semvtr)

# semvtr world render through the binary, and the real SSD reading the picture world it renders.
semvtr_test(world_render_tests
  SOURCES app/world_render_test.cpp
  LIBS semvtr_drone opencv_imgcodecs nlohmann_json::nlohmann_json)
target_compile_definitions(world_render_tests PRIVATE SEMVTR_BINARY="$<TARGET_FILE:semvtr>")
add_dependencies(world_render_tests semvtr)

# The .deb a user installs: cpack builds it, dpkg-deb unpacks it into a temporary root, and that
# semvtr runs `detect` and `serve` from another folder (tests/install/install_test.sh).
find_program(SEMVTR_DPKG_DEB dpkg-deb)
find_program(SEMVTR_CURL curl)
if(SEMVTR_DPKG_DEB AND SEMVTR_CURL)
  add_test(NAME install_deb
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_CPACK_COMMAND}
      ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_INSTALL_FULL_DATADIR}/semvtr)
  set_tests_properties(install_deb PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS install)
endif()
