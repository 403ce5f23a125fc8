#include "bebop/detail/h264_codec.hpp"

#include <string>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <opencv2/imgproc.hpp>

#include "bebop/detail/h264_nal.hpp"
#include "semvtr/drone/bebop/handshake.hpp"

namespace semvtr::bebop::detail {
namespace {

struct CodecFree {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct FrameFree {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct PacketFree {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct ScaleFree {
  void operator()(SwsContext* s) const { sws_freeContext(s); }
};
using CodecPtr = std::unique_ptr<AVCodecContext, CodecFree>;
using FramePtr = std::unique_ptr<AVFrame, FrameFree>;
using PacketPtr = std::unique_ptr<AVPacket, PacketFree>;
using ScalePtr = std::unique_ptr<SwsContext, ScaleFree>;

}  // namespace

struct H264Decoder::Impl {
  CodecPtr codec;
  FramePtr picture{av_frame_alloc()};
  PacketPtr packet{av_packet_alloc()};
  ScalePtr scale;
  RecoveryGate gate;
  bool parameters = false;  // an SPS came: before it FFmpeg decodes nothing and logs each unit
};

namespace {

CodecPtr open_decoder() {
  av_log_set_level(AV_LOG_ERROR);  // FFmpeg logs per process; x264 statistics are noise here
  const AVCodec* c = avcodec_find_decoder(AV_CODEC_ID_H264);
  if (!c) throw BebopError("this FFmpeg has no H.264 decoder");
  CodecPtr codec(avcodec_alloc_context3(c));
  codec->flags |= AV_CODEC_FLAG_LOW_DELAY;
  // Every picture comes out, our RecoveryGate decides which are whole (FFmpeg's own
  // heuristics differ between versions).
  codec->flags |= AV_CODEC_FLAG_OUTPUT_CORRUPT;
  codec->flags2 |= AV_CODEC_FLAG2_SHOW_ALL;
  codec->thread_count = 1;  // frame threading would add a frame of latency per thread
  if (avcodec_open2(codec.get(), c, nullptr) < 0) throw BebopError("cannot open the H.264 decoder");
  return codec;
}

}  // namespace

H264Decoder::H264Decoder() : impl_(std::make_unique<Impl>()) { impl_->codec = open_decoder(); }

H264Decoder::~H264Decoder() = default;

bool H264Decoder::synchronised() const { return impl_->gate.open(); }

void H264Decoder::restart() {
  impl_->codec = open_decoder();  // a fresh context holds no reference picture
  impl_->gate.reset();
  impl_->parameters = false;
}

std::optional<cv::Mat> H264Decoder::decode(std::span<const std::uint8_t> unit, bool damaged) {
  Impl& m = *impl_;
  m.packet->data = const_cast<std::uint8_t*>(unit.data());  // FFmpeg does not write to it
  m.packet->size = static_cast<int>(unit.size());
  const bool whole = m.gate.admit(unit, damaged);  // every unit is decoded: later ones refer to it
  m.parameters = m.parameters || contains(unit, nal_type::sps);
  if (!m.parameters) return std::nullopt;
  if (avcodec_send_packet(m.codec.get(), m.packet.get()) < 0) return std::nullopt;
  std::optional<cv::Mat> out;
  while (avcodec_receive_frame(m.codec.get(), m.picture.get()) == 0) {  // latest wins
    if (!whole) continue;
    AVFrame* f = m.picture.get();
    m.scale.reset(sws_getCachedContext(m.scale.release(), f->width, f->height, static_cast<AVPixelFormat>(f->format),
                                       f->width, f->height, AV_PIX_FMT_BGR24, SWS_BILINEAR, nullptr, nullptr, nullptr));
    if (!m.scale) return std::nullopt;
    // swscale's SIMD writes past the end of unaligned rows: scale into a padded buffer.
    const int stride = (f->width * 3 + 63) & ~63;
    cv::Mat padded(f->height + 1, stride, CV_8UC1);
    std::uint8_t* dst[] = {padded.data};
    const int strides[] = {stride};
    sws_scale(m.scale.get(), f->data, f->linesize, 0, f->height, dst, strides);
    out = cv::Mat(f->height, f->width, CV_8UC3, padded.data, static_cast<std::size_t>(stride)).clone();
  }
  return out;
}

struct H264Encoder::Impl {
  CodecPtr codec;
  FramePtr picture{av_frame_alloc()};
  PacketPtr packet{av_packet_alloc()};
  ScalePtr scale;
  std::int64_t pts = 0;
};

H264Encoder::H264Encoder(const Config& config) : impl_(std::make_unique<Impl>()) {
  av_log_set_level(AV_LOG_ERROR);
  const AVCodec* c = avcodec_find_encoder_by_name("libx264");
  if (!c) c = avcodec_find_encoder(AV_CODEC_ID_H264);
  if (!c) throw BebopError("this FFmpeg has no H.264 encoder (Debian's uses libx264)");
  AVCodecContext* ctx = avcodec_alloc_context3(c);
  impl_->codec.reset(ctx);
  const int width = config.width, height = config.height;
  ctx->width = width;
  ctx->height = height;
  ctx->time_base = AVRational{1, config.fps};
  ctx->framerate = AVRational{config.fps, 1};
  ctx->pix_fmt = AV_PIX_FMT_YUV420P;
  ctx->gop_size = config.key_interval;  // x264's keyint: with intra refresh, the wave period
  ctx->max_b_frames = 0;
  ctx->bit_rate = 2'000'000;
  ctx->thread_count = 1;
  av_opt_set(ctx->priv_data, "preset", "ultrafast", 0);
  av_opt_set(ctx->priv_data, "tune", "zerolatency", 0);
  if (config.intra_refresh && av_opt_set(ctx->priv_data, "intra-refresh", "1", 0) < 0)
    throw BebopError(std::string("the H.264 encoder ") + c->name + " has no intra refresh");
  if (avcodec_open2(ctx, c, nullptr) < 0) throw BebopError("cannot open the H.264 encoder");
  AVFrame* f = impl_->picture.get();
  f->format = AV_PIX_FMT_YUV420P;
  f->width = width;
  f->height = height;
  if (av_frame_get_buffer(f, 0) < 0) throw BebopError("cannot allocate an encoder picture");
  impl_->scale.reset(sws_getContext(width, height, AV_PIX_FMT_BGR24, width, height, AV_PIX_FMT_YUV420P, SWS_BILINEAR,
                                    nullptr, nullptr, nullptr));
}

H264Encoder::~H264Encoder() = default;

Bytes H264Encoder::encode(const cv::Mat& bgr) {
  Impl& m = *impl_;
  AVFrame* f = m.picture.get();
  cv::Mat src = bgr;
  if (src.cols != f->width || src.rows != f->height) cv::resize(bgr, src, cv::Size(f->width, f->height));
  // swscale's SIMD may read past the end of unaligned rows: give it a padded copy.
  cv::Mat padded(f->height + 1, (f->width * 3 + 63) & ~63, CV_8UC1);
  src.copyTo(cv::Mat(f->height, f->width, CV_8UC3, padded.data, padded.step));
  if (av_frame_make_writable(f) < 0) return {};
  const std::uint8_t* in[] = {padded.data};
  const int stride[] = {static_cast<int>(padded.step)};
  sws_scale(m.scale.get(), in, stride, 0, f->height, f->data, f->linesize);
  f->pts = m.pts++;
  Bytes out;
  if (avcodec_send_frame(m.codec.get(), f) < 0) return out;
  while (avcodec_receive_packet(m.codec.get(), m.packet.get()) == 0) {
    out.insert(out.end(), m.packet->data, m.packet->data + m.packet->size);
    av_packet_unref(m.packet.get());
  }
  return out;
}

}  // namespace semvtr::bebop::detail
