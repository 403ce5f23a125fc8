#pragma once
// One strict reader for every JSON the project loads (configurations, world files): each value
// is read with its key path, so that an error names the key and what is wrong with it, e.g.
//   controller.heading_gain: must be within 0..10, got 12
//   w.json: objects[3].size: expected an array of 3 numbers
//   detector.nms: unknown key

#include <array>
#include <cstddef>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace semvtr {

// A value a reader refused: "[origin: ]path: what", the path "(top level)" when empty.
class JsonError : public std::invalid_argument {
 public:
  JsonError(const std::string& origin, const std::string& path, const std::string& what);
  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
};

// The values a number may take. Written lo..hi when closed, else as an interval: (0, 1].
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;
  const char* note = nullptr;  // why, appended to the error in parentheses

  // lo..hi, >= lo, (lo, hi] and [lo, hi).
  static constexpr Range within(double lo, double hi) { return {.min = lo, .max = hi}; }
  static constexpr Range at_least(double lo) { return within(lo, kNone); }
  static constexpr Range above(double lo, double hi = kNone) { return {.min = lo, .max = hi, .min_open = true}; }
  static constexpr Range within_below(double lo, double hi) { return {.min = lo, .max = hi, .max_open = true}; }
  constexpr Range because(const char* why) const {
    Range r = *this;
    r.note = why;
    return r;
  }

  bool contains(double v) const;
  std::string text() const;  // "must be within 0..1", "must be > 0", with the note

 private:
  static constexpr double kNone = std::numeric_limits<double>::infinity();
};

// A JSON value and the key path that led to it. Looking a key up (has, at, read) makes it
// known to reject_unknown(); the reader refers to the value, which must outlive it.
class JsonReader {
 public:
  // `origin` (a file name, or empty) starts every error message.
  explicit JsonReader(const nlohmann::json& value, std::string path = {}, std::string origin = {});

  const nlohmann::json& json() const { return *j_; }
  const std::string& path() const { return path_; }
  [[noreturn]] void fail(const std::string& what) const;
  // Fails at this object's `key` (present or not) unless `ok`: for checks across fields.
  void check(bool ok, std::string_view key, const std::string& what) const;

  // Objects.
  const JsonReader& object() const;  // this, or "expected an object"
  bool has(std::string_view key) const;
  JsonReader at(std::string_view key) const;  // "missing" when absent
  std::vector<std::string> keys() const;
  void reject_unknown() const;  // "unknown key", naming the first key nothing looked up

  // Arrays.
  std::size_t size() const;  // "expected an array" when not one
  JsonReader at(std::size_t index) const;

  // This value as a type; numbers within `range` (and within the type's own range).
  double number(Range range = {}) const;
  float number_float(Range range = {}) const;
  int integer(Range range = {}) const;
  bool boolean() const;
  std::string string() const;
  std::vector<std::string> strings() const;
  // The value named by this string, or an error listing the names.
  template <class E, std::size_t N> E choice(const std::array<std::pair<E, const char*>, N>& names) const {
    std::array<const char*, N> text{};
    for (std::size_t i = 0; i < N; ++i) text[i] = names[i].second;
    return names[index_of(text)].first;
  }

  // Optional keys of an object: `field` keeps its value when `key` is absent.
  void read(std::string_view key, double& field, Range range = {}) const;
  void read(std::string_view key, float& field, Range range = {}) const;
  void read(std::string_view key, int& field, Range range = {}) const;
  void read(std::string_view key, bool& field) const;
  void read(std::string_view key, std::string& field) const;
  void read(std::string_view key, std::vector<std::string>& field) const;
  template <class E, std::size_t N>
  void read(std::string_view key, E& field, const std::array<std::pair<E, const char*>, N>& names) const {
    if (has(key)) field = at(key).choice(names);
  }

 private:
  std::string child_path(std::string_view key) const;
  std::size_t index_of(std::span<const char* const> names) const;

  const nlohmann::json* j_;
  std::string path_, origin_;
  mutable std::vector<std::string> looked_up_;  // bookkeeping for reject_unknown, not the value
};

}  // namespace semvtr
