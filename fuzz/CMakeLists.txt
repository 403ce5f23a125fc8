# The fuzz harnesses (docs/reliability.md): fuzz/<name>.cpp defines LLVMFuzzerTestOneInput and
# fuzz/corpus/<name>/ holds its seed inputs. With SEMVTR_BUILD_FUZZ (the fuzz preset, clang)
# each is a libFuzzer program fuzz_<name>, run by scripts/fuzz.sh; with the tests each is also
# linked with replay_main.cpp into fuzz_smoke_<name>, which ctest runs over the corpus and a few
# thousand mutations of it.

set(SEMVTR_FUZZ_MUTATIONS 3000 CACHE STRING "Mutations of the corpus each fuzz_smoke_ test runs")

if(SEMVTR_BUILD_TESTS)
  add_library(semvtr_fuzz_replay OBJECT replay_main.cpp)
  semvtr_options(semvtr_fuzz_replay)
endif()

# semvtr_fuzz_harness(NAME SOURCES... LIBS... [INCLUDES dir...])
function(semvtr_fuzz_harness name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS;INCLUDES" ${ARGN})
  set(programs "")
  if(SEMVTR_BUILD_FUZZ)
    add_executable(fuzz_${name} ${F_SOURCES})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    list(APPEND programs fuzz_${name})
    set_property(GLOBAL APPEND PROPERTY SEMVTR_FUZZERS fuzz_${name})
  endif()
  if(SEMVTR_BUILD_TESTS)
    add_executable(fuzz_smoke_${name} ${F_SOURCES} $<TARGET_OBJECTS:semvtr_fuzz_replay>)
    list(APPEND programs fuzz_smoke_${name})
    add_test(NAME fuzz_smoke_${name}
      COMMAND fuzz_smoke_${name} --mutations ${SEMVTR_FUZZ_MUTATIONS} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
  foreach(program IN LISTS programs)
    target_link_libraries(${program} PRIVATE ${F_LIBS})
    target_include_directories(${program} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${F_INCLUDES})
    semvtr_options(${program})
  endforeach()
endfunction()

semvtr_fuzz_harness(bebop_frame SOURCES bebop_frame.cpp LIBS semvtr_bebop)
semvtr_fuzz_harness(bebop_event SOURCES bebop_event.cpp LIBS semvtr_bebop)
semvtr_fuzz_harness(bebop_handshake SOURCES bebop_handshake.cpp LIBS semvtr_bebop nlohmann_json::nlohmann_json)
semvtr_fuzz_harness(rtp_h264 SOURCES rtp_h264.cpp LIBS semvtr_bebop
  INCLUDES ${PROJECT_SOURCE_DIR}/drone/src)
semvtr_fuzz_harness(keyframe_codec SOURCES keyframe_codec.cpp LIBS semvtr_storage)
semvtr_fuzz_harness(route_file SOURCES route_file.cpp LIBS semvtr_storage
  INCLUDES ${PROJECT_SOURCE_DIR}/storage/src)
semvtr_fuzz_harness(manifest_json SOURCES manifest_json.cpp LIBS semvtr_storage
  INCLUDES ${PROJECT_SOURCE_DIR}/storage/src)
semvtr_fuzz_harness(world_json SOURCES world_json.cpp LIBS semvtr_drone nlohmann_json::nlohmann_json)

# The HTTP and WebSocket harnesses share one Api fixture (api_fixture.cpp), compiled once.
add_library(semvtr_fuzz_api OBJECT api_fixture.cpp)
target_include_directories(semvtr_fuzz_api PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
target_link_libraries(semvtr_fuzz_api PRIVATE semvtr_server)
semvtr_options(semvtr_fuzz_api)
foreach(name http_api ws_message)
  semvtr_fuzz_harness(${name} SOURCES ${name}.cpp $<TARGET_OBJECTS:semvtr_fuzz_api>
    LIBS semvtr_server INCLUDES ${PROJECT_SOURCE_DIR}/server/src)
endforeach()

# One target that builds every libFuzzer program (scripts/fuzz.sh).
if(SEMVTR_BUILD_FUZZ)
  get_property(fuzzers GLOBAL PROPERTY SEMVTR_FUZZERS)
  add_custom_target(fuzzers DEPENDS ${fuzzers})
endif()

# The seed corpus generator (not built by default): fuzz_make_corpus fuzz/corpus <source dir>.
if(SEMVTR_BUILD_TESTS)
  add_executable(fuzz_make_corpus EXCLUDE_FROM_ALL make_corpus.cpp)
  target_link_libraries(fuzz_make_corpus PRIVATE semvtr_bebop semvtr_storage)
  target_include_directories(fuzz_make_corpus PRIVATE ${PROJECT_SOURCE_DIR}/storage/src)
  semvtr_options(fuzz_make_corpus)
endif()
