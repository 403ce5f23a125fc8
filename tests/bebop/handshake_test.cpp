// The handshake's JSON, both directions.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "semvtr/drone/bebop/handshake.hpp"

using namespace semvtr::bebop;

TEST_CASE("the request carries our ports, and the video ports only with video", "[bebop][handshake]") {
  HandshakeRequest r;
  r.d2c_port = 43210;
  auto j = nlohmann::json::parse(encode_request(r));
  CHECK(j["d2c_port"] == 43210);
  CHECK(j["controller_type"] == "computer");
  CHECK_FALSE(j.contains("arstream2_client_stream_port"));
  r.video_stream_port = 55004;
  r.video_control_port = 55005;
  j = nlohmann::json::parse(encode_request(r));
  CHECK(j["arstream2_client_stream_port"] == 55004);
  CHECK(j["arstream2_client_control_port"] == 55005);
  const HandshakeRequest back = decode_request(encode_request(r));
  CHECK(back.video_stream_port == 55004);
}

TEST_CASE("the request asks for QoS as libARDiscovery does and the reply's answer is read", "[bebop][handshake]") {
  const auto j = nlohmann::json::parse(encode_request(HandshakeRequest{}));
  CHECK(j["qos_mode"] == 1);
  CHECK(decode_request(encode_request(HandshakeRequest{})).qos_mode == 1);
  CHECK(decode_request(R"({"d2c_port":43210})").qos_mode == 0);  // pyparrot sends none
  CHECK(decode_reply(R"({"status":0,"c2d_port":54321,"qos_mode":1})").qos_mode == 1);
  CHECK(decode_reply(R"({"status":0,"c2d_port":54321})").qos_mode == 0);
  HandshakeReply granted;
  granted.c2d_port = 54321;
  granted.qos_mode = 1;
  CHECK(decode_reply(encode_reply(granted)).qos_mode == 1);
}

TEST_CASE("the reply ends with a NUL and is read with or without it", "[bebop][handshake]") {
  const std::string text = encode_reply({0, 54321, 5004, 5005});
  CHECK(text.back() == '\0');
  const HandshakeReply r = decode_reply(text);
  CHECK(r.status == 0);
  CHECK(r.c2d_port == 54321);
  CHECK(r.video_server_stream_port == 5004);
  const HandshakeReply typical =
      decode_reply(R"({"status":0,"c2d_port":54321,"c2d_update_port":51,"c2d_user_port":21,"qos_mode":0,)"
                   R"("arstream2_server_stream_port":5004,"arstream2_server_control_port":5005})");
  CHECK(typical.c2d_port == 54321);
  CHECK(typical.video_server_control_port == 5005);
}

TEST_CASE("a refusal is a status, bad replies are errors", "[bebop][handshake]") {
  CHECK(decode_reply(std::string(R"({"status":-3999})") + '\0').status == -3999);
  CHECK(describe_status(-3999).find("another controller") != std::string::npos);
  CHECK_THROWS_AS(decode_reply("not json"), BebopError);
  CHECK_THROWS_AS(decode_reply(R"({"c2d_port":54321})"), BebopError);
  CHECK_THROWS_AS(decode_reply(R"({"status":0,"c2d_port":70000})"), BebopError);
  CHECK(decode_request(R"({"d2c_port":"43210","controller_type":"computer"})").d2c_port == 43210);
}

// Found by fuzz/bebop_handshake.cpp: {"d2c_port":"80492"} was accepted as port 80492.
TEST_CASE("a port sent as a string is checked like a number", "[bebop][handshake]") {
  CHECK_THROWS_AS(decode_request(R"({"d2c_port":"80492"})"), BebopError);
  CHECK_THROWS_AS(decode_request(R"({"d2c_port":"0"})"), BebopError);
  CHECK_THROWS_AS(decode_request(R"({"d2c_port":"43210abc"})"), BebopError);
  CHECK_THROWS_AS(decode_request(R"({"d2c_port":43210,"arstream2_client_stream_port":"99999",)"
                                 R"("arstream2_client_control_port":55005})"),
                  BebopError);
}

TEST_CASE("a name that is not a string reads as empty, not as an exception", "[bebop][handshake]") {
  const HandshakeRequest r = decode_request(R"({"d2c_port":43210,"controller_type":7,"controller_name":[]})");
  CHECK(r.d2c_port == 43210);
  CHECK(r.controller_type.empty());
  CHECK(r.controller_name.empty());
}

TEST_CASE("an integer beyond int is not truncated into a port or a status", "[bebop][handshake]") {
  CHECK_THROWS_AS(decode_reply(R"({"status":0,"c2d_port":4294967297})"), BebopError);  // 2^32 + 1
  CHECK_THROWS_AS(decode_reply(R"({"status":4294967296})"), BebopError);
  CHECK_THROWS_AS(decode_reply(R"({"status":0,"c2d_port":54321,"arstream2_server_control_port":70000})"), BebopError);
}
