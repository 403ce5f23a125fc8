#pragma once
// The networking threads' loop.

namespace boost::asio {
class io_context;
}

namespace semvtr::server::detail {

// Runs `ioc` until it is stopped. An exception out of a handler (the session it belonged to is
// gone with it) is logged and the loop runs on: one escaped exception never ends the process.
void run_io(boost::asio::io_context& ioc);

}  // namespace semvtr::server::detail
