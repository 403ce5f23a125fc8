#include "semvtr/storage/flight_store.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <ctime>
#include <system_error>

#include "detail/file_io.hpp"
#include "detail/flight_summaries.hpp"
#include "detail/route_layout.hpp"
#include "semvtr/storage/route_store.hpp"

namespace semvtr {
namespace {

namespace fs = std::filesystem;
constexpr const char* kExtension = ".flight";
constexpr std::uint64_t kPruneStep = std::uint64_t(1) << 20;  // a growing flight prunes the others every MiB

// Appends to the flight's file, cutting a failed write back, while holding its flock.
class FileSink final : public FlightSink {
 public:
  FileSink(detail::File file, detail::FileLock lock) : file_(std::move(file)), lock_(std::move(lock)) {}
  void append(const std::vector<std::uint8_t>& bytes) override {
    file_.append_all(bytes, size_);
    size_ += bytes.size();
  }
  void sync() override { file_.sync(); }

 private:
  detail::File file_;
  detail::FileLock lock_;
  std::uint64_t size_ = 0;
};

std::string start_stamp() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[96];
  std::snprintf(text, sizeof text, "%04d%02d%02d-%02d%02d%02d-%03d", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return text;
}

// A new flight file under a fresh id; the id is in `id`.
detail::File create_flight_file(const FlightStore& store, const FlightHeader& header, std::string& id) {
  const std::string base = start_stamp() + "-" + std::string(to_string(header.kind));
  for (int n = 1;; ++n) {
    id = n == 1 ? base : base + "-" + std::to_string(n);
    const fs::path path = store.path(id);
    if (fs::exists(path)) continue;
    try {
      return detail::File::create_new(path);
    } catch (const StoreError&) {
      if (errno != EEXIST || n > 100) throw;
    }
  }
}

bool being_recorded(const fs::path& file) { return !detail::FileLock::try_exclusive(file).has_value(); }

std::optional<std::int32_t> keyframe_of(const FlightTick& t) {
  if (!t.step.repeat || !t.step.repeat->keyframe) return std::nullopt;
  return t.step.repeat->keyframe->value;
}

void add_tick(FlightSummary& s, const FlightTick& t, double& first_s) {
  if (s.ticks++ == 0) first_s = t.t_s;
  s.duration_s = t.t_s - first_s;
  if (!t.step.repeat) return;
  const std::string& event = t.step.repeat->event;
  if (event == "localized") s.relocalized.push_back({t.index, t.t_s, keyframe_of(t)});
  if (event == "lost") s.lost.push_back({t.index, t.t_s, keyframe_of(t)});
}

std::string id_of(const fs::path& file) { return file.stem().string(); }

// Oldest first: by id, which a "-2" suffix sorts after its first (not so the file names: '-' < '.').
bool older(const fs::path& a, const fs::path& b) { return id_of(a) < id_of(b); }

// A flight file that is not one, or lost its header: listed, so that the operator sees it and
// can delete it.
FlightSummary unreadable(const fs::path& file, const std::string& id, const std::string& why) {
  FlightSummary s;
  s.id = id;
  s.outcome = "unreadable";
  s.reason = why;
  s.problems = {why};
  std::error_code ec;
  s.bytes = fs::file_size(file, ec);
  return s;
}

// The whole file read once; the outcome stays empty without an end record.
FlightSummary read_summary(const fs::path& file, const std::string& id) {
  std::optional<FlightReader> opened;
  try {
    opened.emplace(file);
  } catch (const StoreError& e) {
    if (e.kind != StoreError::Kind::corrupt) throw;
    return unreadable(file, id, e.what());
  }
  FlightReader& reader = *opened;
  FlightSummary s;
  s.id = id;
  s.header = reader.header();
  double first_s = 0;
  while (const std::optional<FlightTick> t = reader.next_tick()) add_tick(s, *t, first_s);
  s.images = reader.images();
  if (reader.end()) s.outcome = reader.end()->outcome, s.reason = reader.end()->reason;
  std::error_code ec;
  s.bytes = fs::file_size(file, ec);
  s.problems = reader.problems();
  return s;
}

}  // namespace

FlightStore::FlightStore(const fs::path& data_dir, FlightStoreConfig config)
    : dir_(data_dir / "flights"),
      config_(config),
      summaries_(std::make_shared<detail::FlightSummaries>()),
      timelines_(std::make_shared<detail::FlightTimelines>()) {}

fs::path FlightStore::path(const std::string& id) const {
  detail::check_route_id(id);
  return dir_ / (id + kExtension);
}

std::unique_ptr<FlightRecorder> FlightStore::start(FlightHeader header, const Route* route) const {
  if (header.started_utc.empty()) header.started_utc = detail::now_utc_iso();
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw StoreError(StoreError::Kind::io, dir_.string() + ": cannot create: " + ec.message());
  prune();
  std::string id;
  detail::File file = create_flight_file(*this, header, id);
  std::optional<detail::FileLock> lock = detail::FileLock::try_exclusive(path(id));
  if (!lock) throw StoreError(StoreError::Kind::io, path(id).string() + ": cannot be locked for recording");
  FlightRecorderConfig config;
  config.image_hz = config_.image_hz;
  config.heatmap_every_ticks = config_.heatmap_every_ticks;
  config.keep_going = [store = *this, id, next = kPruneStep](std::uint64_t bytes, std::string& why) mutable {
    if (bytes < next) return true;
    next = bytes + kPruneStep;
    if (bytes > store.config_.budget_bytes) {
      why = store.path(id).string() + ": the flight alone outgrew the flights' budget of " +
            std::to_string(store.config_.budget_bytes) + " bytes; recording stopped";
      return false;
    }
    store.prune(id);
    return true;
  };
  auto sink = std::make_unique<FileSink>(std::move(file), std::move(*lock));
  return std::make_unique<FlightRecorder>(std::move(sink), header, route, std::move(config), id);
}

std::vector<FlightSummary> FlightStore::list(std::vector<std::string>* problems) const {
  std::vector<FlightSummary> out;
  std::error_code ec;
  std::vector<fs::path> files;
  if (!fs::exists(dir_, ec)) return out;
  for (const auto& entry : fs::directory_iterator(dir_, ec))
    if (entry.path().extension() == kExtension) files.push_back(entry.path());
  if (ec) throw StoreError(StoreError::Kind::io, dir_.string() + ": cannot list: " + ec.message());
  std::sort(files.begin(), files.end(), older);
  for (const fs::path& file : files) {
    try {
      out.push_back(summary(id_of(file)));
    } catch (const StoreError& e) {
      if (problems) problems->push_back(e.what());
    }
  }
  return out;
}

FlightSummary FlightStore::summary(const std::string& id) const {
  const fs::path file = path(id);
  // Whether it is being recorded is asked anew each time; the rest is remembered while the file is unchanged.
  const bool recording = being_recorded(file);
  FlightSummary s = summaries_->of(file, [&] { return read_summary(file, id); });
  s.recording = recording;
  if (s.outcome.empty()) s.outcome = recording ? "recording" : "interrupted";
  return s;
}

std::vector<FlightTick> FlightStore::ticks(const std::string& id, std::int64_t from, std::int64_t to,
                                           std::size_t limit) const {
  FlightReader reader(path(id));
  std::vector<FlightTick> out;
  while (out.size() < limit) {
    std::optional<FlightTick> t = reader.next_tick();
    if (!t || t->index >= to) break;
    if (t->index >= from) out.push_back(std::move(*t));
  }
  return out;
}

FlightTimeline FlightStore::timeline(const std::string& id) const {
  const fs::path file = path(id);
  return timelines_->of(file, [&] { return read_flight_timeline(file); });
}

std::optional<FlightImage> FlightStore::image(const std::string& id, double t_s) const {
  const FlightTimeline tl = timeline(id);
  const FlightImageRef* ref = nearest_image(tl, t_s);
  if (!ref) return std::nullopt;
  return read_flight_image(path(id), *ref);
}

void FlightStore::remove(const std::string& id) const {
  const fs::path file = path(id);
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw StoreError(StoreError::Kind::not_found, "no flight " + id);
  const std::optional<detail::FileLock> lock = detail::FileLock::try_exclusive(file);
  if (!lock)
    throw StoreError(StoreError::Kind::in_use, "flight " + id + " is being recorded; it can be deleted once it ends");
  if (!fs::remove(file, ec) || ec)
    throw StoreError(StoreError::Kind::io, file.string() + ": cannot delete: " + ec.message());
}

std::vector<std::string> FlightStore::prune(const std::string& keep) const {
  std::error_code ec;
  std::vector<std::pair<fs::path, std::uint64_t>> files;
  std::uint64_t total = 0;
  for (const auto& entry : fs::directory_iterator(dir_, ec)) {
    const std::uint64_t size = entry.file_size(ec);
    if (ec) continue;
    total += size;
    if (entry.path().extension() == kExtension) files.emplace_back(entry.path(), size);
  }
  std::sort(files.begin(), files.end(), [](const auto& a, const auto& b) { return older(a.first, b.first); });
  std::vector<std::string> removed;
  for (const auto& [file, size] : files) {
    if (total <= config_.budget_bytes) break;
    if (id_of(file) == keep) continue;
    const std::optional<detail::FileLock> lock = detail::FileLock::try_exclusive(file);
    if (!lock || !fs::remove(file, ec)) continue;
    total -= size;
    removed.push_back(id_of(file));
  }
  return removed;
}

}  // namespace semvtr
