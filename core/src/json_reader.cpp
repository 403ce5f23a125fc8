#include "semvtr/core/json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

#include <nlohmann/json.hpp>

namespace semvtr {
namespace {

// Whole numbers as integers (1000000, not 1e+06), others in six significant digits.
std::string number_text(double v) {
  if (std::abs(v) < 1e15 && v == std::floor(v)) return std::to_string(static_cast<long long>(v));
  std::ostringstream s;
  s << v;
  return s.str();
}

constexpr Range kIntRange = Range::within(std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
// A double beyond a float's range has no float value (converting it is undefined).
constexpr Range kFloatRange = Range::within(-std::numeric_limits<float>::max(), std::numeric_limits<float>::max());

}  // namespace

JsonError::JsonError(const std::string& origin, const std::string& path, const std::string& what)
    : std::invalid_argument((origin.empty() ? "" : origin + ": ") + (path.empty() ? "(top level)" : path) + ": " +
                            what),
      path_(path) {}

bool Range::contains(double v) const { return (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max); }

std::string Range::text() const {
  std::string out = "must be ";
  if (std::isinf(max))
    out += (min_open ? "> " : ">= ") + number_text(min);
  else if (std::isinf(min))
    out += (max_open ? "< " : "<= ") + number_text(max);
  else if (!min_open && !max_open)
    out += "within " + number_text(min) + ".." + number_text(max);
  else
    out += std::string("within ") + (min_open ? "(" : "[") + number_text(min) + ", " + number_text(max) +
           (max_open ? ")" : "]");
  if (note) out += std::string(" (") + note + ")";
  return out;
}

JsonReader::JsonReader(const nlohmann::json& value, std::string path, std::string origin)
    : j_(&value), path_(std::move(path)), origin_(std::move(origin)) {}

void JsonReader::fail(const std::string& what) const { throw JsonError(origin_, path_, what); }

void JsonReader::check(bool ok, std::string_view key, const std::string& what) const {
  if (!ok) throw JsonError(origin_, child_path(key), what);
}

std::string JsonReader::child_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

const JsonReader& JsonReader::object() const {
  if (!j_->is_object()) fail("expected an object, got " + j_->dump());
  return *this;
}

bool JsonReader::has(std::string_view key) const {
  object();
  looked_up_.emplace_back(key);
  return j_->contains(key);
}

JsonReader JsonReader::at(std::string_view key) const {
  if (!has(key)) throw JsonError(origin_, child_path(key), "missing");
  return JsonReader(j_->find(key).value(), child_path(key), origin_);
}

std::vector<std::string> JsonReader::keys() const {
  object();
  std::vector<std::string> out;
  for (const auto& [key, _] : j_->items()) out.push_back(key);
  return out;
}

void JsonReader::reject_unknown() const {
  for (const auto& [key, _] : object().j_->items())
    if (std::find(looked_up_.begin(), looked_up_.end(), key) == looked_up_.end())
      throw JsonError(origin_, child_path(key), "unknown key");
}

std::size_t JsonReader::size() const {
  if (!j_->is_array()) fail("expected an array, got " + j_->dump());
  return j_->size();
}

JsonReader JsonReader::at(std::size_t index) const {
  if (index >= size()) fail("expected at least " + std::to_string(index + 1) + " elements");
  return JsonReader((*j_)[index], path_ + "[" + std::to_string(index) + "]", origin_);
}

double JsonReader::number(Range range) const {
  if (!j_->is_number()) fail("expected a number, got " + j_->dump());
  const double v = j_->get<double>();
  if (!range.contains(v)) fail(range.text() + ", got " + j_->dump());
  return v;
}

float JsonReader::number_float(Range range) const {
  const double v = number(range);
  if (!kFloatRange.contains(v)) fail(kFloatRange.text() + ", got " + j_->dump());
  return static_cast<float>(v);
}

int JsonReader::integer(Range range) const {
  if (!j_->is_number_integer()) fail("expected an integer, got " + j_->dump());
  // Checked before narrowing: 4294967306 must not pass as 10.
  const double v = j_->is_number_unsigned() ? double(j_->get<std::uint64_t>()) : double(j_->get<std::int64_t>());
  if (!range.contains(v)) fail(range.text() + ", got " + j_->dump());
  if (!kIntRange.contains(v)) fail(kIntRange.text() + ", got " + j_->dump());
  return static_cast<int>(v);
}

bool JsonReader::boolean() const {
  if (!j_->is_boolean()) fail("expected true or false, got " + j_->dump());
  return j_->get<bool>();
}

std::string JsonReader::string() const {
  if (!j_->is_string()) fail("expected a string, got " + j_->dump());
  return j_->get<std::string>();
}

std::vector<std::string> JsonReader::strings() const {
  const auto is_string = [](const nlohmann::json& e) { return e.is_string(); };
  if (!j_->is_array() || !std::all_of(j_->begin(), j_->end(), is_string))
    fail("expected an array of strings, got " + j_->dump());
  return j_->get<std::vector<std::string>>();
}

std::size_t JsonReader::index_of(std::span<const char* const> names) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (*j_ == names[i]) return i;
  std::string expected = "expected ";
  for (std::size_t i = 0; i < names.size(); ++i)
    expected += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + std::string("\"") + names[i] + "\"";
  fail(expected + ", got " + j_->dump());
}

void JsonReader::read(std::string_view key, double& field, Range range) const {
  if (has(key)) field = at(key).number(range);
}
void JsonReader::read(std::string_view key, float& field, Range range) const {
  if (has(key)) field = at(key).number_float(range);
}
void JsonReader::read(std::string_view key, int& field, Range range) const {
  if (has(key)) field = at(key).integer(range);
}
void JsonReader::read(std::string_view key, bool& field) const {
  if (has(key)) field = at(key).boolean();
}
void JsonReader::read(std::string_view key, std::string& field) const {
  if (has(key)) field = at(key).string();
}
void JsonReader::read(std::string_view key, std::vector<std::string>& field) const {
  if (has(key)) field = at(key).strings();
}

}  // namespace semvtr
