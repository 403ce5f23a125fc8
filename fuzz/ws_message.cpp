// Stream messages (Api::on_stream_message, docs/api.md) in a row, one a line: the first byte
// picks the client's role (0 observer, else operator) and whether the vehicle flies (bit 1).
// Every reply is a JSON object with a string "type".

#include "api_fixture.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace semvtr;
  using server::detail::Role;
  fuzz::Input in(data, size);
  const std::uint8_t mode = in.u8();
  const Role role = (mode & 1) ? Role::operator_ : Role::observer;
  fuzz::ApiFixture fixture((mode & 2) ? FlyingState::hovering : FlyingState::landed);
  server::detail::Api& api = fixture.api();
  fuzz::check_stream_message(api.hello(role));
  for (int i = 0; i < 16 && !in.empty(); ++i)
    if (const auto reply = api.on_stream_message(role, in.line())) fuzz::check_stream_message(*reply);
  return 0;
}
