#include "semvtr/drone/bebop/fake_bebop.hpp"

#include <array>
#include <atomic>
#include <cmath>
#include <deque>
#include <mutex>
#include <numbers>
#include <random>
#include <thread>

#include <boost/asio.hpp>

#include "bebop/detail/h264_codec.hpp"
#include "semvtr/core/angles.hpp"
#include "semvtr/drone/bebop/events.hpp"
#include "semvtr/drone/bebop/handshake.hpp"
#include "semvtr/drone/bebop/network.hpp"
#include "semvtr/drone/bebop/rtp.hpp"
#include "semvtr/drone/simulator.hpp"

namespace semvtr::bebop {
namespace {

namespace asio = boost::asio;
using asio::ip::tcp;
using asio::ip::udp;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// The ranges pyparrot enforces for a Bebop 2 (fact sheet §15): the fake reports them as its own.
constexpr SettingRange kTiltRange{10, 5, 30}, kVerticalRange{1, 0.5f, 2.5f}, kRotationRange{90, 10, 200};

FlyingStateCode to_code(FlyingState s) {
  switch (s) {
    case FlyingState::landed:
      return FlyingStateCode::landed;
    case FlyingState::takingoff:
      return FlyingStateCode::takingoff;
    case FlyingState::hovering:
      return FlyingStateCode::hovering;
    case FlyingState::flying:
      return FlyingStateCode::flying;
    case FlyingState::landing:
      return FlyingStateCode::landing;
    case FlyingState::emergency:
    case FlyingState::unknown:
      return FlyingStateCode::emergency;
  }
  return FlyingStateCode::emergency;
}

float clamp_to(const SettingRange& r, float v) { return std::min(std::max(v, r.min), r.max); }

// The simulator flies the airframe's velocities as fractions of these (and follows them at once),
// far above anything the airframe reaches.
constexpr double kSimSpeedScale_mps = 100, kSimYawScale_dps = 10000;

// The world the fake's simulator runs: the airframe, not the world's vehicle model, sets the
// velocities.
World airframe_world(World w) {
  w.vehicle.max_speed_mps = kSimSpeedScale_mps;
  w.vehicle.max_yaw_rate_dps = kSimYawScale_dps;
  w.vehicle.response_time_s = 0;
  return w;
}

bool airborne(FlyingState s) {
  return s == FlyingState::takingoff || s == FlyingState::hovering || s == FlyingState::flying ||
         s == FlyingState::landing;
}

detail::H264Encoder::Config encoder_config(const FakeBebopOptions& o, const cv::Mat& picture) {
  return {.width = picture.cols & ~1,
          .height = picture.rows & ~1,
          .fps = o.video_fps,
          .key_interval = o.video_key_interval > 0 ? o.video_key_interval : o.video_fps,
          .intra_refresh = o.video_refresh == VideoRefresh::intra};
}

struct Session {
  udp::endpoint d2c;
  std::optional<udp::endpoint> video;
  NetworkEndpoint net;
  Clock::time_point last_heard;
};

}  // namespace

struct FakeBebop::Impl {
  explicit Impl(FakeBebopOptions o)
      : options(std::move(o)),
        sim(airframe_world(options.world), options.seed),
        rng(options.seed),
        airframe(options.airframe) {}

  // I/O thread
  void do_accept();
  void on_handshake(std::shared_ptr<tcp::socket> s, std::shared_ptr<std::string> text);
  void read_request(std::shared_ptr<tcp::socket> s, std::shared_ptr<std::string> text);
  void do_receive();
  void do_receive_rtcp();
  void on_datagram(std::size_t n);
  void on_command(const NetFrame& f);
  void reply_settings();
  void reply_states();
  // Runs `fn` (with mu held) start_up_reply_ms from now, if the session is still the same one.
  template <class Fn> void later(Fn fn);
  bool update_battery_alert();
  void do_step();
  void send_navdata();
  void do_tick();
  void event(Bytes payload) { session->net.send(buffer_id::d2c_event, std::move(payload)); }
  void navdata(Bytes payload) { session->net.send(buffer_id::d2c_navdata, std::move(payload)); }
  void flush();
  void transmit(const Bytes& datagram);
  double battery() const {
    return battery_override.value_or(
        std::max(0.0, options.battery_start_percent - 100 * airborne_s / options.battery_life_s));
  }
  std::uint8_t battery_byte() const {
    return static_cast<std::uint8_t>(std::lround(std::clamp(battery(), 0.0, 100.0)));
  }
  bool chance(double p) { return p > 0 && std::uniform_real_distribution<>(0, 1)(rng) < p; }
  template <class Fn> void every(asio::steady_timer& t, int ms, Fn fn);
  // video thread
  void video_loop();

  FakeBebopOptions options;
  asio::io_context io;
  tcp::acceptor acceptor{io};
  udp::socket c2d{io}, video_socket{io}, rtcp_socket{io};
  udp::endpoint rtcp_sender;
  std::array<std::uint8_t, 1500> rtcp_rx{};
  udp::endpoint sender;
  std::array<std::uint8_t, 65536> rx{};
  asio::steady_timer tick{io}, step_timer{io}, navdata_timer{io}, ping_timer{io};
  std::thread thread, video_thread;
  std::atomic<bool> running{false};
  int bound_port = 0, c2d_bound_port = 0;
  std::optional<Bytes> held;  // a datagram held back for reordering

  mutable std::mutex mu;  // guards everything below (the video thread renders the simulator)
  Simulator sim;
  std::mt19937_64 rng;
  std::optional<Session> session;
  int session_number = 0;      // which handshake the session came from
  bool settings_sent = false;  // AllSettingsChanged queued in this session
  FakeBebopStats stats;
  Clock::time_point pcmd_at{};
  bool silent = false;
  std::optional<double> battery_override;
  AlertCode alert = AlertCode::none;
  FlyingState reported_state = FlyingState::landed;
  SettingRange tilt = kTiltRange, vertical = kVerticalRange, rotation = kRotationRange;
  Airframe airframe;
  double airborne_s = 0;  // for the battery
};

template <class Fn> void FakeBebop::Impl::later(Fn fn) {
  if (options.start_up_reply_ms <= 0) return fn();
  auto timer = std::make_shared<asio::steady_timer>(io, milliseconds(options.start_up_reply_ms));
  timer->async_wait([this, timer, number = session_number, fn](boost::system::error_code ec) {
    std::lock_guard lock(mu);
    if (ec || !session || session_number != number) return;
    fn();
    flush();
  });
}

template <class Fn> void FakeBebop::Impl::every(asio::steady_timer& t, int ms, Fn fn) {
  t.expires_after(milliseconds(ms));
  t.async_wait([this, &t, ms, fn](boost::system::error_code ec) {
    if (ec) return;
    {
      std::lock_guard lock(mu);
      fn();
    }
    every(t, ms, fn);
  });
}

void FakeBebop::Impl::do_accept() {
  auto s = std::make_shared<tcp::socket>(io);
  acceptor.async_accept(*s, [this, s](boost::system::error_code ec) {
    if (ec == asio::error::operation_aborted) return;
    if (!ec && s->remote_endpoint().address().is_loopback())  // loopback only, always
      read_request(s, std::make_shared<std::string>());
    do_accept();
  });
}

void FakeBebop::Impl::read_request(std::shared_ptr<tcp::socket> s, std::shared_ptr<std::string> text) {
  auto chunk = std::make_shared<std::array<char, 512>>();
  s->async_read_some(asio::buffer(*chunk), [this, s, text, chunk](boost::system::error_code ec, std::size_t n) {
    text->append(chunk->data(), n);
    // The request is complete once it parses (with or without a trailing NUL).
    bool complete = false;
    try {
      decode_request(*text);
      complete = true;
    } catch (const BebopError&) {
    }
    if (complete || ec) return on_handshake(s, text);
    if (text->size() > 4096) return;  // not a handshake: drop the connection
    read_request(s, text);
  });
}

void FakeBebop::Impl::on_handshake(std::shared_ptr<tcp::socket> s, std::shared_ptr<std::string> text) {
  HandshakeReply reply;
  std::optional<HandshakeRequest> request;
  try {
    request = decode_request(*text);
  } catch (const BebopError&) {
    return;  // the real drone just closes on garbage
  }
  {
    std::lock_guard lock(mu);
    reply.status = options.refuse_status != 0 ? options.refuse_status : session ? -3999 : 0;
    if (reply.status != 0) {
      ++stats.refusals;
    } else {
      ++stats.handshakes;
      stats.connected = true;
      stats.qos_mode_requested = request->qos_mode;
      reply.qos_mode = request->qos_mode == 1 ? 1 : 0;  // the drone echoes it
      ++session_number;
      settings_sent = false;
      const auto peer = s->remote_endpoint().address();
      session.emplace(Session{
          udp::endpoint(peer, static_cast<unsigned short>(request->d2c_port)), std::nullopt,
          NetworkEndpoint(drone_outputs(milliseconds(options.ack_timeout_ms), options.ack_retries), drone_inputs()),
          Clock::now()});
      reply.c2d_port = c2d_bound_port;
      if (request->video_stream_port && options.video) {
        session->video = udp::endpoint(peer, static_cast<unsigned short>(*request->video_stream_port));
        reply.video_server_stream_port = video_socket.local_endpoint().port();
        reply.video_server_control_port = rtcp_socket.local_endpoint().port();
      }
    }
  }
  auto out = std::make_shared<std::string>(encode_reply(reply));
  asio::async_write(*s, asio::buffer(*out), [s, out](boost::system::error_code, std::size_t) {
    boost::system::error_code ignored;
    s->shutdown(tcp::socket::shutdown_both, ignored);
  });
}

void FakeBebop::Impl::do_receive() {
  c2d.async_receive_from(asio::buffer(rx), sender, [this](boost::system::error_code ec, std::size_t n) {
    if (ec == asio::error::operation_aborted) return;
    if (!ec) {
      std::lock_guard lock(mu);
      on_datagram(n);
    }
    do_receive();
  });
}

void FakeBebop::Impl::do_receive_rtcp() {
  rtcp_socket.async_receive_from(asio::buffer(rtcp_rx), rtcp_sender,
                                 [this](boost::system::error_code ec, std::size_t n) {
                                   if (ec == asio::error::operation_aborted) return;
                                   if (!ec && n >= 8 && (rtcp_rx[0] >> 6) == 2 && rtcp_rx[1] == 201) {
                                     std::lock_guard lock(mu);
                                     ++stats.receiver_reports;
                                   }
                                   do_receive_rtcp();
                                 });
}

void FakeBebop::Impl::on_datagram(std::size_t n) {
  if (!session || sender.address() != session->d2c.address()) return;
  if (silent || chance(options.drop_share)) {
    ++stats.datagrams_dropped;
    return;
  }
  const auto now = Clock::now();
  session->last_heard = now;
  for (const auto& f : session->net.receive(std::span(rx.data(), n), now)) on_command(f);
  stats.pongs_received = session->net.stats().pongs_received;
  stats.pings_received = session->net.stats().pings_received;
  stats.duplicates_dropped = session->net.stats().duplicates_dropped;
  stats.foreign_frames = session->net.stats().foreign_frames;
  flush();
}

void FakeBebop::Impl::on_command(const NetFrame& f) {
  auto reader = CommandReader::open(f.payload);
  if (!reader) return;
  CommandReader& r = *reader;
  const CommandId id = r.id();
  try {
    if (id == ids::pcmd) {
      Pcmd p;
      p.flag = r.u8();
      p.roll = r.i8();
      p.pitch = r.i8();
      p.yaw = r.i8();
      p.gaz = r.i8();
      p.timestamp_and_seq = r.u32();
      ++stats.pcmds;
      if (!(p == Pcmd{})) ++stats.nonzero_pcmds;
      stats.last_pcmd = p;
      pcmd_at = Clock::now();
    } else if (id == ids::take_off) {
      ++stats.takeoffs;
      if (sim.flying_state() == FlyingState::landed) sim.takeoff();
    } else if (id == ids::landing) {
      ++stats.landings;
      sim.land();
    } else if (id == ids::emergency) {
      ++stats.emergencies;
      sim.emergency();
    } else if (id == ids::flat_trim) {
      ++stats.flat_trims;
      event(CommandWriter(ids::flat_trim_changed).take());
    } else if (id == ids::max_tilt) {
      tilt.current = clamp_to(tilt, r.f32());
      stats.max_tilt_deg = tilt.current;
      event(msg::setting_changed(ids::max_tilt_changed, tilt.current, tilt.min, tilt.max));
    } else if (id == ids::max_vertical_speed) {
      vertical.current = clamp_to(vertical, r.f32());
      stats.max_vertical_speed_mps = vertical.current;
      event(msg::setting_changed(ids::max_vertical_speed_changed, vertical.current, vertical.min, vertical.max));
    } else if (id == ids::max_rotation_speed) {
      rotation.current = clamp_to(rotation, r.f32());
      stats.max_rotation_speed_dps = rotation.current;
      event(msg::setting_changed(ids::max_rotation_speed_changed, rotation.current, rotation.min, rotation.max));
    } else if (id == ids::video_enable) {
      stats.video_enabled = r.u8() != 0;
      event(msg::video_enable_changed(stats.video_enabled ? VideoStateCode::enabled : VideoStateCode::disabled));
    } else if (id == ids::video_stream_mode) {
      stats.video_stream_mode = r.i32();
      event(msg::video_stream_mode_changed(stats.video_stream_mode));
    } else if (id == ids::camera_orientation_v2) {
      ++stats.camera_v2_commands;
      const float tilt = r.f32(), pan = r.f32();
      if (options.camera_orientation_v2) stats.camera_tilt_deg = tilt, stats.camera_pan_deg = pan;
    } else if (id == ids::camera_orientation) {
      ++stats.camera_v1_commands;
      const float tilt = r.i8(), pan = r.i8();
      stats.camera_tilt_deg = tilt, stats.camera_pan_deg = pan;
    } else if (id == ids::current_date) {
      stats.current_date = r.string();
    } else if (id == ids::current_time) {
      stats.current_time = r.string();
    } else if (id == ids::all_settings) {
      ++stats.all_settings;
      later([this] { reply_settings(); });
    } else if (id == ids::all_states) {
      ++stats.all_states;
      if (!settings_sent) ++stats.all_states_early;
      later([this] { reply_states(); });
    }
  } catch (const DecodeError&) {
    // a short command is ignored, like the real drone does
  }
}

void FakeBebop::Impl::reply_settings() {
  event(msg::setting_changed(ids::max_tilt_changed, tilt.current, tilt.min, tilt.max));
  event(msg::setting_changed(ids::max_vertical_speed_changed, vertical.current, vertical.min, vertical.max));
  event(msg::setting_changed(ids::max_rotation_speed_changed, rotation.current, rotation.min, rotation.max));
  event(msg::product_version_changed("4.7.1-fake", "HW_05"));
  event(msg::camera_settings_changed(static_cast<float>(options.world.camera.hfov_deg), 35, -35, 17, -83));
  event(msg::all_settings_changed());
  settings_sent = true;
}

// A low battery raises its alert (once per level); true when the alert changed.
bool FakeBebop::Impl::update_battery_alert() {
  const double level = battery();
  const AlertCode battery_alert = level <= 10   ? AlertCode::critical_battery
                                  : level <= 20 ? AlertCode::low_battery
                                                : AlertCode::none;
  if (battery_alert == AlertCode::none || battery_alert == alert) return false;
  alert = battery_alert;
  return true;
}

void FakeBebop::Impl::reply_states() {
  update_battery_alert();  // the states are the current ones, even before the next step
  reported_state = sim.flying_state();
  navdata(msg::battery_state_changed(battery_byte()));
  event(msg::flying_state_changed(to_code(reported_state)));
  event(msg::alert_state_changed(alert));
  event(msg::video_enable_changed(stats.video_enabled ? VideoStateCode::enabled : VideoStateCode::disabled));
  event(msg::default_camera_orientation(0, 0));
  if (options.camera_orientation_v2) event(msg::default_camera_orientation_v2(0, 0));
  event(msg::all_states_changed());
}

void FakeBebop::Impl::do_step() {
  const bool fresh = Clock::now() - pcmd_at < milliseconds(options.pcmd_hold_ms);
  const Pcmd pcmd = fresh && stats.last_pcmd ? *stats.last_pcmd : Pcmd{};
  const double dt = options.step_interval_ms / 1000.0;
  const FlyingState state = sim.flying_state();
  if (state == FlyingState::hovering || state == FlyingState::flying)
    airframe.step(pcmd, {tilt.current, vertical.current, rotation.current}, dt);
  else
    airframe.stop();
  if (airborne(state)) airborne_s += dt;
  const AirframeVelocity& v = airframe.velocity();
  sim.step({v.forward_mps / kSimSpeedScale_mps, v.left_mps / kSimSpeedScale_mps, v.up_mps / kSimSpeedScale_mps,
            v.yaw_rate_rps / deg_to_rad(kSimYawScale_dps)},
           dt);
  if (!session) return;
  if (sim.flying_state() != reported_state) {
    reported_state = sim.flying_state();
    event(msg::flying_state_changed(to_code(reported_state)));
  }
  if (update_battery_alert()) event(msg::alert_state_changed(alert));
  flush();
}

void FakeBebop::Impl::send_navdata() {
  if (!session) return;
  const Pose p = sim.pose();
  const Telemetry t = sim.telemetry();
  navdata(msg::battery_state_changed(battery_byte()));
  const double bebop_yaw = std::remainder(std::numbers::pi / 2 - p.yaw, 2 * std::numbers::pi);
  navdata(msg::attitude_changed(static_cast<float>(t.roll_rad), static_cast<float>(t.pitch_rad),
                                static_cast<float>(bebop_yaw)));
  navdata(msg::speed_changed(static_cast<float>(t.speed_y_mps), static_cast<float>(t.speed_x_mps),
                             static_cast<float>(-t.speed_z_mps)));
  navdata(msg::altitude_changed(p.z));
  navdata(msg::position_changed(500, 500, 500));  // no GPS fix indoors
  flush();
}

void FakeBebop::Impl::do_tick() {
  if (!session) return;
  if (Clock::now() - session->last_heard > milliseconds(options.session_timeout_ms)) {
    session.reset();  // like the real drone: the controller must shake hands again
    stats.connected = false;
    stats.video_enabled = false;
    ++stats.sessions_ended;
    return;
  }
  flush();
}

void FakeBebop::Impl::flush() {
  if (!session) return;
  for (const Bytes& d : session->net.flush(Clock::now())) transmit(d);
}

void FakeBebop::Impl::transmit(const Bytes& d) {
  if (silent || chance(options.drop_share)) {
    ++stats.datagrams_dropped;
    return;
  }
  boost::system::error_code ignored;
  const auto send = [&](const Bytes& b) { c2d.send_to(asio::buffer(b), session->d2c, 0, ignored); };
  if (!held && chance(options.reorder_share)) {
    held = d;
    return;
  }
  send(d);
  if (held) {
    send(*held);
    held.reset();
  }
  if (chance(options.duplicate_share)) send(d);
}

void FakeBebop::Impl::video_loop() {
  struct Pending {
    Clock::time_point due;
    int session;
    udp::endpoint target;
    std::vector<Bytes> packets;
  };
  std::deque<Pending> pending;  // encoded pictures waiting out the latency, in order
  std::unique_ptr<detail::H264Encoder> encoder;
  std::uint16_t seq = 0;
  std::uint32_t frame_index = 0;
  int streamed_session = 0, skip = 0;
  const auto period = std::chrono::microseconds(1'000'000 / std::max(1, options.video_fps));
  const auto send_due = [&] {
    while (!pending.empty() && pending.front().due <= Clock::now()) {
      Pending p = std::move(pending.front());
      pending.pop_front();
      {
        std::lock_guard lock(mu);
        if (silent || !session || session_number != p.session) continue;  // the session it was for is gone
        ++stats.video_frames_sent;
      }
      for (const Bytes& packet : p.packets) {
        boost::system::error_code ignored;
        video_socket.send_to(asio::buffer(packet), p.target, 0, ignored);
      }
    }
  };
  auto next = Clock::now() + period;
  while (running) {
    std::this_thread::sleep_until(pending.empty() ? next : std::min(next, pending.front().due));
    send_due();
    if (Clock::now() < next) continue;
    next += period;
    std::optional<udp::endpoint> target;
    cv::Mat picture;
    Clock::time_point due;
    int number = 0;
    {
      std::lock_guard lock(mu);
      if (!session || !session->video || !stats.video_enabled || silent) continue;
      target = session->video;
      picture = sim.render();
      if (streamed_session != session_number) skip = options.video_skip_frames;
      streamed_session = number = session_number;
      const int jitter = options.video_latency_jitter_ms;
      const int latency =
          options.video_latency_ms + (jitter > 0 ? std::uniform_int_distribution(-jitter, jitter)(rng) : 0);
      due = Clock::now() + milliseconds(std::max(0, latency));
    }
    if (picture.empty()) continue;
    if (!encoder) encoder = std::make_unique<detail::H264Encoder>(encoder_config(options, picture));
    const Bytes unit = encoder->encode(picture);  // the stream goes on while pictures are skipped
    const auto timestamp = static_cast<std::uint32_t>(std::uint64_t{frame_index++} * kRtpClockHz /
                                                      static_cast<std::uint32_t>(options.video_fps));
    if (skip > 0) {
      --skip;
      continue;
    }
    if (!pending.empty()) due = std::max(due, pending.back().due);  // no picture overtakes another
    pending.push_back({due, number, *target, packetize_h264(unit, seq, timestamp, kBebopSsrc)});
    send_due();
  }
}

FakeBebop::FakeBebop(FakeBebopOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}

FakeBebop::~FakeBebop() { stop(); }

void FakeBebop::start() {
  Impl& m = *impl_;
  if (m.running) return;
  const auto loopback = asio::ip::make_address("127.0.0.1");
  // Names the port that is taken: the fixed ones clash with another fake (or a real controller).
  const auto failure = [](const char* what, int port, const boost::system::system_error& e) {
    return std::runtime_error(std::string("fake Bebop: cannot listen on 127.0.0.1:") + std::to_string(port) + " (" +
                              what + "): " + e.code().message() + "; port 0 picks a free one");
  };
  try {
    m.acceptor.open(tcp::v4());
    m.acceptor.set_option(tcp::acceptor::reuse_address(true));
    m.acceptor.bind(tcp::endpoint(loopback, static_cast<unsigned short>(m.options.port)));
    m.acceptor.listen();
    m.bound_port = m.acceptor.local_endpoint().port();
  } catch (const boost::system::system_error& e) {
    throw failure("TCP handshake", m.options.port, e);
  }
  const auto bind_udp = [&](udp::socket& s, int port, const char* what) {
    try {
      s.open(udp::v4());
      s.bind(udp::endpoint(loopback, static_cast<unsigned short>(port)));
      return static_cast<int>(s.local_endpoint().port());
    } catch (const boost::system::system_error& e) {
      throw failure(what, port, e);
    }
  };
  m.c2d_bound_port = bind_udp(m.c2d, m.options.c2d_port, "UDP c2d");
  bind_udp(m.video_socket, m.options.video_stream_port, "UDP video stream");
  bind_udp(m.rtcp_socket, m.options.video_control_port, "UDP video control");
  boost::system::error_code ignored;  // a smaller buffer only drops video packets under load
  m.video_socket.set_option(asio::socket_base::send_buffer_size(4 << 20), ignored);
  m.running = true;
  m.do_accept();
  m.do_receive();
  m.do_receive_rtcp();
  m.every(m.tick, 10, [&m] { m.do_tick(); });
  m.every(m.step_timer, m.options.step_interval_ms, [&m] { m.do_step(); });
  m.every(m.navdata_timer, m.options.navdata_interval_ms, [&m] { m.send_navdata(); });
  m.every(m.ping_timer, m.options.ping_interval_ms, [&m] {
    if (m.session) m.session->net.ping(Clock::now());
  });
  m.thread = std::thread([&m] { m.io.run(); });
  if (m.options.video) m.video_thread = std::thread([&m] { m.video_loop(); });
}

void FakeBebop::stop() {
  Impl& m = *impl_;
  if (!m.running.exchange(false)) return;
  if (m.video_thread.joinable()) m.video_thread.join();
  asio::post(m.io, [&m] {
    boost::system::error_code ignored;
    m.acceptor.close(ignored);
    m.c2d.close(ignored);
    m.video_socket.close(ignored);
    m.rtcp_socket.close(ignored);
    m.tick.cancel();
    m.step_timer.cancel();
    m.navdata_timer.cancel();
    m.ping_timer.cancel();
    m.io.stop();  // a timer that fired before its cancel would otherwise re-arm
  });
  m.thread.join();
}

int FakeBebop::port() const { return impl_->bound_port; }
int FakeBebop::c2d_port() const { return impl_->c2d_bound_port; }

void FakeBebop::set_silent(bool silent) {
  std::lock_guard lock(impl_->mu);
  impl_->silent = silent;
}
void FakeBebop::set_drop_share(double share) {
  std::lock_guard lock(impl_->mu);
  impl_->options.drop_share = share;
}
void FakeBebop::set_refuse_status(int status) {
  std::lock_guard lock(impl_->mu);
  impl_->options.refuse_status = status;
}
void FakeBebop::set_battery(double percent) {
  std::lock_guard lock(impl_->mu);
  impl_->battery_override = percent;
}
void FakeBebop::raise_alert(AlertCode alert) {
  asio::post(impl_->io, [this, alert] {
    std::lock_guard lock(impl_->mu);
    impl_->alert = alert;
    if (!impl_->session) return;
    impl_->event(msg::alert_state_changed(alert));
    impl_->flush();
  });
}

FakeBebopStats FakeBebop::stats() const {
  std::lock_guard lock(impl_->mu);
  return impl_->stats;
}
Pose FakeBebop::pose() const {
  std::lock_guard lock(impl_->mu);
  return impl_->sim.pose();
}
FlyingState FakeBebop::flying_state() const {
  std::lock_guard lock(impl_->mu);
  return impl_->sim.flying_state();
}

}  // namespace semvtr::bebop
