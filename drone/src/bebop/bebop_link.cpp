#include "semvtr/drone/bebop/bebop_link.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <ctime>
#include <mutex>
#include <thread>

#include <boost/asio.hpp>

#include "bebop/detail/video_receiver.hpp"
#include "semvtr/drone/bebop/messages.hpp"

namespace semvtr::bebop {
namespace {

namespace asio = boost::asio;
using asio::ip::tcp;
using asio::ip::udp;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

std::string local_time(const char* format) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  std::array<char, 64> text{};
  std::strftime(text.data(), text.size(), format, &tm);
  return text.data();
}

// A TCP connection whose every step shares one deadline (the handshake's timeout), and that
// gives up at once when `cancel` turns true (close() during a reconnection).
class TimedTcp {
 public:
  TimedTcp(Clock::time_point deadline, const std::atomic<bool>& cancel) : deadline_(deadline), cancel_(cancel) {}
  tcp::socket& socket() { return socket_; }

  // Starts `op(handler)` and runs it to completion; on timeout closes the socket and throws.
  template <class Op>
  boost::system::error_code step(Op op, const std::string& timeout_message, std::size_t* bytes = nullptr) {
    bool done = false;
    boost::system::error_code ec;
    op([&](boost::system::error_code e, std::size_t n = 0) {
      ec = e, done = true;
      if (bytes) *bytes = n;
    });
    io_.restart();
    while (!done && !cancel_ && Clock::now() < deadline_)
      io_.run_one_until(std::min(deadline_, Clock::now() + milliseconds(50)));
    if (done) return ec;
    boost::system::error_code ignored;
    socket_.close(ignored);
    io_.restart();
    io_.run();  // lets the cancelled operation finish before its handler's captures go
    throw BebopError(cancel_ ? "the link was closed during the handshake" : timeout_message);
  }

 private:
  asio::io_context io_;
  tcp::socket socket_{io_};
  Clock::time_point deadline_;
  const std::atomic<bool>& cancel_;
};

// libARDiscovery's QoS: IP precedence 6 (DSCP CS6) on the link's datagrams.
constexpr int kTosCs6 = 0xC0;

}  // namespace

struct BebopLink::Impl {
  explicit Impl(BebopConfig c)
      : config(std::move(c)),
        net(new_network()),
        max_tilt(config.max_tilt_deg),
        max_vertical(config.max_vertical_speed_mps),
        max_rotation(config.max_rotation_speed_dps),
        camera_tilt(config.camera_tilt_deg),
        camera_pan(config.camera_pan_deg),
        video_on(config.video),
        speed_loop(new_speed_loop()) {}

  NetworkEndpoint new_network() const {
    return NetworkEndpoint(controller_outputs(milliseconds(config.ack_timeout_ms), config.ack_retries));
  }
  SpeedLoop new_speed_loop() const { return SpeedLoop(config.speed_loop, pcmd_scale().airframe); }
  // What a command means to the drone now (the limits as last set).
  PcmdScale pcmd_scale() const {
    return {.max_speed_mps = config.max_speed_mps,
            .limits = {max_tilt, max_vertical, max_rotation},
            .airframe = {.drag_per_s = config.airframe_drag_per_s}};
  }
  double seconds(Clock::time_point t) const { return std::chrono::duration<double>(t - connected_at).count(); }

  // --- connection ---------------------------------------------------------------------------
  std::string where() const { return config.address + ":" + std::to_string(config.discovery_port); }
  // The TCP handshake; on success the drone's UDP endpoint is known. Any thread before the I/O
  // thread runs, then the I/O thread only.
  HandshakeReply handshake();
  HandshakeRequest open_channels(const asio::ip::address& local);
  // A new session on the I/O thread: fresh sequence numbers, the drone's state unknown, the
  // start-up sequence from the beginning.
  void begin_session(Clock::time_point now);
  void start_up_sequence();
  void on_start_up_event(const CommandId& id);
  void send_camera_orientation();
  void set_link(LinkState s);  // with mu held

  // --- I/O thread only ----------------------------------------------------------------------
  void do_receive();
  void on_receive(std::size_t bytes);
  void on_event(const NetFrame& frame);
  void do_tick();
  void try_reconnect(Clock::time_point now);
  void do_pcmd();
  void flush();
  void send(std::uint8_t buffer, Bytes payload, bool retry_forever = false) {
    net.send(buffer, std::move(payload), retry_forever);
    flush();
  }
  // From any thread: queue a message through the I/O thread. Outside connect()..close(), and
  // while the link is lost or reconnecting, it is dropped: a take-off must not fire on a later
  // connection or session.
  void post(std::uint8_t buffer, Bytes payload, bool retry_forever = false) {
    if (!connected) return;
    asio::post(io, [this, buffer, p = std::move(payload), retry_forever]() mutable {
      if (!link_carries_commands()) return;
      send(buffer, std::move(p), retry_forever);
    });
  }
  // From any thread: `remember` stores a setting for the next session's start-up and returns its
  // message, sent now when the link carries commands.
  template <class Remember> void post_setting(Remember remember) {
    if (!connected) return;
    asio::post(io, [this, remember]() mutable {
      Bytes message = remember();
      if (link_carries_commands()) send(buffer_id::c2d_ack, std::move(message));
    });
  }
  bool link_carries_commands() {
    std::lock_guard lock(mu);
    return session && semvtr::link_ok(link);
  }
  void on_picture(cv::Mat picture, double timestamp_s);
  Telemetry telemetry_locked() const;

  BebopConfig config;
  asio::io_context io;
  udp::socket socket{io};
  udp::endpoint drone;
  udp::endpoint sender;
  asio::steady_timer tick{io}, pcmd_timer{io};
  std::thread thread;
  NetworkEndpoint net;
  std::array<std::uint8_t, 65536> rx{};
  Clock::time_point connected_at, session_at, last_ping, next_attempt;
  enum class StartUp { settings, states, done } start_up = StartUp::settings;
  // What the start-up sequence sends; set_* change them so that a new session keeps them.
  double max_tilt, max_vertical, max_rotation, camera_tilt, camera_pan;
  bool video_on;
  Bytes camera_message;
  int camera_repeats = 0;  // libARController repeats an orientation for 10 PCMD cycles
  SpeedLoop speed_loop;    // fed by SpeedChanged, read by the PCMD timer
  std::unique_ptr<detail::VideoReceiver> video;
  asio::ip::address video_local;
  std::atomic<bool> connected{false};  // commands are dropped outside connect()..close()
  std::atomic<bool> closing{false};    // cancels a handshake in progress
  bool receiving = false;              // the receive loop runs (I/O thread)
  bool was_closed = false;             // an io_context once stopped is not restarted

  mutable std::mutex mu;  // guards everything below
  std::condition_variable frame_ready;
  DroneState state;
  VelocityCommand command = VelocityCommand::hover();
  Clock::time_point command_at{};
  bool session = false;  // a handshake stands: frames go to the drone
  LinkState link = LinkState::connecting;
  bool link_lost = false;
  int reconnections = 0;
  std::string last_reconnect_error;
  NetworkStats stats;
  std::optional<Frame> frame;  // latest, not yet taken
  std::uint64_t frames_decoded = 0;
  CameraSize camera{0, 0};
  bool closed = false;

  // A copy of one of the members above, taken under the lock.
  template <class T> T read(const T& member) const {
    std::lock_guard lock(mu);
    return member;
  }
};

HandshakeRequest BebopLink::Impl::open_channels(const asio::ip::address& local) {
  boost::system::error_code ec;
  // A reconnection keeps the sockets while the same local address reaches the drone.
  const bool keep = socket.is_open() && socket.local_endpoint(ec).address() == local && !ec;
  if (!keep) {
    if (socket.is_open()) socket.close(ec);  // from an earlier session or a failed attempt
    receiving = false;
    socket.open(local.is_v4() ? udp::v4() : udp::v6());
    socket.bind(udp::endpoint(local, static_cast<unsigned short>(config.d2c_port)), ec);
    if (ec) throw BebopError("cannot listen on UDP port " + std::to_string(config.d2c_port) + ": " + ec.message());
  }
  HandshakeRequest request;
  request.d2c_port = socket.local_endpoint().port();
  request.controller_name = config.controller_name;
  if (config.video) {
    if (!video || video_local != local) {
      const bool running = video != nullptr;
      if (video) video->stop();
      video = std::make_unique<detail::VideoReceiver>(
          local, config.video_port, [this](cv::Mat picture, double t) { on_picture(std::move(picture), t); });
      video_local = local;
      if (running) video->start();
    }
    request.video_stream_port = video->rtp_port();
    request.video_control_port = video->rtp_port() + 1;
  }
  return request;
}

HandshakeReply BebopLink::Impl::handshake() {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(config.address, ec);
  if (ec) throw BebopError("'" + config.address + "' is not an IP address");
  TimedTcp conn(Clock::now() + milliseconds(config.handshake_timeout_ms), closing);
  tcp::socket& s = conn.socket();
  const tcp::endpoint target(address, static_cast<unsigned short>(config.discovery_port));
  ec = conn.step([&](auto h) { s.async_connect(target, h); },
                 "no answer from the Bebop at " + where() + " (timed out); is this computer on the Bebop's Wi-Fi?");
  if (ec)
    throw BebopError("cannot reach the Bebop at " + where() + ": " + ec.message() +
                     "; is this computer on the Bebop's Wi-Fi and the drone switched on?");

  // Our UDP sockets listen on the address that reached the drone: the drone answers there.
  const std::string text = encode_request(open_channels(s.local_endpoint().address()));
  ec = conn.step([&](auto h) { asio::async_write(s, asio::buffer(text), h); },
                 "timed out sending the handshake to " + where());
  if (ec) throw BebopError("sending the handshake to " + where() + " failed: " + ec.message());

  std::string reply;
  std::array<char, 512> chunk{};
  for (;;) {
    std::size_t got = 0;
    ec = conn.step([&](auto h) { s.async_read_some(asio::buffer(chunk), h); },
                   "the Bebop at " + where() + " did not answer the handshake in time", &got);
    reply.append(chunk.data(), got);
    if (reply.find('\0') != reply.npos || ec == asio::error::eof) break;
    if (ec) throw BebopError("reading the handshake reply from " + where() + " failed: " + ec.message());
    if (reply.size() > 65536) throw BebopError("the handshake reply from " + where() + " is too long");
  }
  if (reply.empty()) throw BebopError("the Bebop at " + where() + " closed the connection without a reply");
  const HandshakeReply r = decode_reply(reply);
  if (r.status != 0)
    throw BebopError("the Bebop at " + where() + " refused the connection: " + describe_status(r.status));
  drone = udp::endpoint(s.remote_endpoint().address(), static_cast<unsigned short>(r.c2d_port));
  if (r.qos_mode == 1 && drone.address().is_v4()) {
    boost::system::error_code ignored;  // an unmarked datagram still arrives, just less favoured
    socket.set_option(asio::detail::socket_option::integer<IPPROTO_IP, IP_TOS>(kTosCs6), ignored);
  }
  if (video) video->begin_stream(drone.address(), r.video_server_control_port.value_or(5005));
  return r;
}

void BebopLink::Impl::set_link(LinkState s) {
  link = s;
  if (s == LinkState::lost) link_lost = true;
}

void BebopLink::Impl::begin_session(Clock::time_point now) {
  net = new_network();
  speed_loop = new_speed_loop();  // no report of this session yet: open loop until one comes
  session_at = last_ping = now;
  {
    std::lock_guard lock(mu);
    state = DroneState{};  // unknown until this session's AllSettings and AllStates say
    session = true;
    stats = net.stats();
  }
  start_up_sequence();
}

void BebopLink::Impl::start_up_sequence() {
  using namespace buffer_id;
  // libARController's order: date, time, AllSettings; AllStates only once AllSettingsChanged
  // has come, and the link is ready on AllStatesChanged (both requests retry forever).
  net.send(c2d_ack, msg::current_date(local_time("%Y-%m-%d")));
  net.send(c2d_ack, msg::current_time(local_time("T%H%M%S%z")));
  net.send(c2d_ack, msg::all_settings(), true);
  start_up = StartUp::settings;
  camera_repeats = 0;
}

void BebopLink::Impl::on_start_up_event(const CommandId& id) {
  using namespace buffer_id;
  if (start_up == StartUp::settings && id == ids::all_settings_changed) {
    start_up = StartUp::states;
    net.send(c2d_ack, msg::all_states(), true);
  } else if (start_up == StartUp::states && id == ids::all_states_changed) {
    start_up = StartUp::done;
    // The drone's state is known: our limits, the video and the camera (V1 or V2 as it said).
    net.send(c2d_ack, msg::max_tilt(static_cast<float>(max_tilt)));
    net.send(c2d_ack, msg::max_vertical_speed(static_cast<float>(max_vertical)));
    net.send(c2d_ack, msg::max_rotation_speed(static_cast<float>(max_rotation)));
    if (config.video) net.send(c2d_ack, msg::video_stream_mode(0));  // low latency
    net.send(c2d_ack, msg::video_enable(video_on));
    send_camera_orientation();
    std::lock_guard lock(mu);
    if (link != LinkState::lost) set_link(LinkState::connected);
  }
}

void BebopLink::Impl::send_camera_orientation() {
  bool v2 = false;
  {
    std::lock_guard lock(mu);
    v2 = state.camera_orientation_v2;
  }
  const auto whole = [](double deg) { return static_cast<std::int8_t>(std::lround(std::clamp(deg, -128.0, 127.0))); };
  camera_message = v2 ? msg::camera_orientation_v2(static_cast<float>(camera_tilt), static_cast<float>(camera_pan))
                      : msg::camera_orientation(whole(camera_tilt), whole(camera_pan));
  camera_repeats = 10;
}

void BebopLink::Impl::flush() {
  for (const Bytes& d : net.flush(Clock::now())) {
    boost::system::error_code ec;
    socket.send_to(asio::buffer(d), drone, 0, ec);  // a lost datagram is the protocol's business
  }
}

void BebopLink::Impl::do_receive() {
  receiving = true;
  socket.async_receive_from(asio::buffer(rx), sender, [this](boost::system::error_code ec, std::size_t n) {
    if (ec == asio::error::operation_aborted || !receiving) return;
    if (!ec) on_receive(n);
    do_receive();
  });
}

void BebopLink::Impl::on_receive(std::size_t bytes) {
  if (sender.address() != drone.address()) return;  // only the drone we shook hands with
  {
    std::lock_guard lock(mu);
    if (!session) return;  // the old session's frames, while we shake hands again
  }
  const auto frames = net.receive(std::span(rx.data(), bytes), Clock::now());
  for (const auto& f : frames) on_event(f);
  flush();  // acks and pongs at once
}

void BebopLink::Impl::on_event(const NetFrame& f) {
  const bool navdata = f.buffer == buffer_id::d2c_navdata;
  std::optional<CommandId> id;
  {
    std::lock_guard lock(mu);
    try {
      apply_event(f.payload, state);
      if (auto r = CommandReader::open(f.payload)) id = r->id();
    } catch (const DecodeError&) {
      return;  // a malformed event changes nothing
    }
    if (id == ids::speed_changed) speed_loop.measured(body_speed(state.telemetry), seconds(Clock::now()));
    if (navdata && !config.video) {
      Frame fr;
      fr.timestamp_s = std::chrono::duration<double>(Clock::now() - connected_at).count();
      fr.telemetry = state.telemetry;
      frame = std::move(fr);
      frame_ready.notify_all();
    }
  }
  if (id) on_start_up_event(*id);
}

void BebopLink::Impl::try_reconnect(Clock::time_point now) {
  try {
    handshake();  // blocks this thread; nothing else is due without a session
    begin_session(Clock::now());
    if (!receiving) do_receive();
    std::lock_guard lock(mu);
    ++reconnections;
    last_reconnect_error.clear();
  } catch (const BebopError& e) {
    next_attempt = now + milliseconds(config.reconnect_interval_ms);
    std::lock_guard lock(mu);
    last_reconnect_error = e.what();
  }
}

void BebopLink::Impl::do_tick() {
  const auto now = Clock::now();
  bool in_session = false;
  {
    std::lock_guard lock(mu);
    in_session = session;
  }
  if (!in_session && now >= next_attempt && !closing) try_reconnect(now);
  {
    std::lock_guard lock(mu);
    in_session = session;
  }
  if (in_session) {
    if (now - last_ping >= milliseconds(config.ping_interval_ms)) {
      net.ping(now);
      last_ping = now;
    }
    flush();  // retransmissions
    const auto silence = now - net.last_receive().value_or(session_at);
    std::lock_guard lock(mu);
    if (silence >= milliseconds(config.reconnect_after_ms)) {
      // The drone drops a silent controller after 5 s; we stop sending so that it does, and
      // shake hands again. Until then the drone's state is not known.
      session = false;
      state = DroneState{};
      set_link(LinkState::reconnecting);
      next_attempt = now;
    } else if (silence >= milliseconds(config.link_timeout_ms)) {
      if (link != LinkState::lost) set_link(LinkState::lost);
    } else if (link == LinkState::lost) {  // frames again on the same session
      set_link(start_up == StartUp::done ? LinkState::connected
               : reconnections > 0       ? LinkState::reconnecting
                                         : LinkState::connecting);
    }
    stats = net.stats();
  }
  tick.expires_after(milliseconds(10));
  tick.async_wait([this](boost::system::error_code ec) {
    if (!ec) do_tick();
  });
}

void BebopLink::Impl::do_pcmd() {
  Pcmd p;
  bool in_session = false;
  {
    std::lock_guard lock(mu);
    in_session = session;
    const auto now = Clock::now();
    // Only a ready link flies the command; otherwise the drone hovers (never blind). The speed
    // loop flies it while the drone does, and forgets its integral at every hover.
    const bool fly = link == LinkState::connected && now - command_at < milliseconds(config.command_fresh_ms);
    const bool airborne =
        state.telemetry.flying_state == FlyingState::hovering || state.telemetry.flying_state == FlyingState::flying;
    if (fly && airborne) {
      p = speed_loop.pcmd(command, pcmd_scale(), seconds(now));
    } else {
      if (fly) p = to_pcmd(command, pcmd_scale());  // on the ground the drone ignores it
      speed_loop.bypassed(p, seconds(now));
    }
  }
  if (in_session) {
    net.send(buffer_id::c2d_non_ack, msg::pcmd(p));
    if (camera_repeats > 0) {
      --camera_repeats;
      net.send(buffer_id::c2d_non_ack, camera_message);
    }
    flush();
  }
  // A steady cadence, but no burst of catch-up PCMDs after the thread was held up.
  const auto interval = milliseconds(config.pcmd_interval_ms);
  pcmd_timer.expires_at(std::max(pcmd_timer.expiry() + interval, Clock::now()));
  pcmd_timer.async_wait([this](boost::system::error_code ec) {
    if (!ec) do_pcmd();
  });
}

void BebopLink::Impl::on_picture(cv::Mat picture, double timestamp_s) {
  std::lock_guard lock(mu);
  Frame fr;
  fr.timestamp_s = timestamp_s;
  fr.image = std::move(picture);
  fr.telemetry = state.telemetry;
  camera = {fr.image.cols, fr.image.rows};
  ++frames_decoded;
  frame = std::move(fr);
  frame_ready.notify_all();
}

BebopLink::BebopLink(BebopConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}

BebopLink::~BebopLink() { close(); }

void BebopLink::connect() {
  Impl& m = *impl_;
  if (m.connected) throw BebopError("already connected to " + m.where());
  if (m.was_closed) throw BebopError("this link to " + m.where() + " was closed; make a new one");
  m.handshake();
  m.connected = true;
  m.connected_at = Clock::now();
  m.begin_session(m.connected_at);
  m.do_receive();
  m.tick.expires_after(milliseconds(0));
  m.tick.async_wait([&m](boost::system::error_code ec) {
    if (!ec) m.do_tick();
  });
  m.pcmd_timer.expires_after(milliseconds(m.config.pcmd_interval_ms));
  m.pcmd_timer.async_wait([&m](boost::system::error_code ec) {
    if (!ec) m.do_pcmd();
  });
  m.thread = std::thread([&m] { m.io.run(); });
  if (m.video) m.video->start();
}

void BebopLink::close() {
  Impl& m = *impl_;
  if (!m.connected.exchange(false)) return;
  m.closing = true;  // a reconnection's handshake gives up within 50 ms
  m.was_closed = true;
  asio::post(m.io, [&m] {
    if (m.link_carries_commands()) {
      m.net.send(buffer_id::c2d_non_ack, msg::pcmd({}));  // a last hover
      m.flush();
    }
    m.tick.cancel();
    m.pcmd_timer.cancel();
    boost::system::error_code ignored;
    m.socket.close(ignored);
    m.io.stop();  // a timer that fired before its cancel would otherwise re-arm
  });
  m.thread.join();
  if (m.video) m.video->stop();  // after the I/O thread: a reconnection may have replaced it
  std::lock_guard lock(m.mu);
  m.closed = true;
  m.frame_ready.notify_all();
}

bool BebopLink::wait_ready(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    if (link_state() == LinkState::connected) return true;
    std::this_thread::sleep_for(milliseconds(10));
  }
  return false;
}

void BebopLink::takeoff() { impl_->post(buffer_id::c2d_ack, msg::take_off()); }
void BebopLink::land() {
  command(VelocityCommand::hover());  // positive gaz would cancel the landing
  impl_->post(buffer_id::c2d_ack, msg::landing());
}
void BebopLink::emergency() {
  command(VelocityCommand::hover());
  impl_->post(buffer_id::c2d_emergency, msg::emergency(), true);
}
void BebopLink::flat_trim() { impl_->post(buffer_id::c2d_ack, msg::flat_trim()); }

void BebopLink::command(const VelocityCommand& c) {
  std::lock_guard lock(impl_->mu);
  impl_->command = c;
  impl_->command_at = Clock::now();
}

// A limit is remembered for the next session, and sent now when the link carries commands.
void BebopLink::set_max_tilt(double degrees) {
  impl_->post_setting([m = impl_.get(), degrees] {
    m->max_tilt = degrees;
    return msg::max_tilt(static_cast<float>(degrees));
  });
}
void BebopLink::set_max_vertical_speed(double mps) {
  impl_->post_setting([m = impl_.get(), mps] {
    m->max_vertical = mps;
    return msg::max_vertical_speed(static_cast<float>(mps));
  });
}
void BebopLink::set_max_rotation_speed(double dps) {
  impl_->post_setting([m = impl_.get(), dps] {
    m->max_rotation = dps;
    return msg::max_rotation_speed(static_cast<float>(dps));
  });
}
void BebopLink::set_camera_orientation(double tilt_deg, double pan_deg) {
  if (!impl_->connected) return;
  asio::post(impl_->io, [m = impl_.get(), tilt_deg, pan_deg] {
    m->camera_tilt = tilt_deg;
    m->camera_pan = pan_deg;
    // Before AllStatesChanged the drone has not said V1 or V2: the start-up sends it then.
    if (m->start_up == Impl::StartUp::done) m->send_camera_orientation();
  });
}
void BebopLink::set_video(bool on) {
  impl_->post_setting([m = impl_.get(), on] {
    m->video_on = on;
    return msg::video_enable(on);
  });
}

std::optional<Frame> BebopLink::next_frame(std::chrono::milliseconds timeout) {
  std::unique_lock lock(impl_->mu);
  impl_->frame_ready.wait_for(lock, timeout, [&] { return impl_->frame || impl_->closed; });
  std::optional<Frame> out = std::move(impl_->frame);
  impl_->frame.reset();
  if (out) out->telemetry = impl_->telemetry_locked();
  return out;
}

Telemetry BebopLink::Impl::telemetry_locked() const {
  Telemetry t = state.telemetry;
  t.link = link;
  t.alerts.clear();
  if (state.alert != AlertCode::none) t.alerts.emplace_back(alert_name(state.alert));
  // Every battery alert, and a low reading, also says "low_battery": the mission lands on it.
  const bool low =
      is_battery_alert(state.alert) || (t.battery_percent && *t.battery_percent <= config.low_battery_percent);
  if (low && state.alert != AlertCode::low_battery) t.alerts.emplace_back("low_battery");
  if (!t.link_ok()) t.alerts.emplace_back("link_lost");
  return t;
}

Telemetry BebopLink::telemetry() const {
  std::lock_guard lock(impl_->mu);
  return impl_->telemetry_locked();
}

CameraSize BebopLink::camera() const {
  std::lock_guard lock(impl_->mu);
  if (impl_->camera.width_px > 0) return impl_->camera;
  return {impl_->config.camera_width_px, impl_->config.camera_height_px};
}

std::string BebopLink::describe() const { return "Bebop 2 at " + impl_->config.address; }

bool BebopLink::link_lost() const { return impl_->read(impl_->link_lost); }

LinkState BebopLink::link_state() const { return impl_->read(impl_->link); }

int BebopLink::reconnections() const { return impl_->read(impl_->reconnections); }

std::string BebopLink::last_reconnect_error() const { return impl_->read(impl_->last_reconnect_error); }

DroneState BebopLink::state() const { return impl_->read(impl_->state); }

NetworkStats BebopLink::network_stats() const { return impl_->read(impl_->stats); }

std::uint64_t BebopLink::frames_decoded() const { return impl_->read(impl_->frames_decoded); }

}  // namespace semvtr::bebop
