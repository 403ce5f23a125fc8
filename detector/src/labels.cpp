#include "detail/labels.hpp"

#include <array>
#include <charconv>
#include <fstream>
#include <sstream>
#include <utility>

#include "semvtr/core/coco.hpp"
#include "semvtr/detector/detector.hpp"

namespace semvtr::detail {
namespace {

// Darknet's coco.names spells six classes its own way.
constexpr std::array<std::pair<std::string_view, std::string_view>, 6> kAliases = {{
    {"motorbike", "motorcycle"},
    {"aeroplane", "airplane"},
    {"sofa", "couch"},
    {"pottedplant", "potted plant"},
    {"diningtable", "dining table"},
    {"tvmonitor", "tv"},
}};

std::string_view trim(std::string_view s) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!s.empty() && space(s.front())) s.remove_prefix(1);
  while (!s.empty() && space(s.back())) s.remove_suffix(1);
  return s;
}

// "17  dog" -> {17, "dog"}; a line without a leading number keeps `fallback_id`.
std::pair<int, std::string_view> split_label(std::string_view line, int fallback_id) {
  int id = 0;
  const auto [end, ec] = std::from_chars(line.data(), line.data() + line.size(), id);
  const std::size_t digits = static_cast<std::size_t>(end - line.data());
  if (ec != std::errc() || digits == line.size() || (line[digits] != ' ' && line[digits] != '\t'))
    return {fallback_id, line};
  return {id, trim(line.substr(digits))};
}

}  // namespace

int coco_id_of_label(std::string_view name) {
  for (const auto& [alias, coco] : kAliases)
    if (name == alias) name = coco;
  return coco_class_id(name).value_or(-1);
}

std::vector<int> parse_label_map(std::string_view text) {
  std::vector<int> map;
  int line_number = 0;
  while (!text.empty()) {
    const std::size_t eol = text.find('\n');
    const std::string_view line = trim(text.substr(0, eol));
    text.remove_prefix(eol == std::string_view::npos ? text.size() : eol + 1);
    if (line.empty()) continue;
    const auto [id, name] = split_label(line, line_number++);
    if (id < 0) continue;
    if (static_cast<std::size_t>(id) >= map.size()) map.resize(static_cast<std::size_t>(id) + 1, -1);
    map[static_cast<std::size_t>(id)] = coco_id_of_label(name);
  }
  return map;
}

std::vector<int> load_label_map(const std::string& path) {
  if (path.empty()) {  // the 80 COCO classes in order: label i is COCO class i
    std::vector<int> map(kCocoClassCount);
    for (int i = 0; i < kCocoClassCount; ++i) map[static_cast<std::size_t>(i)] = i;
    return map;
  }
  std::ifstream in(path);
  if (!in)
    throw DetectorError("labels file '" + path +
                        "' cannot be read (the SSD's labels come with "
                        "`bash scripts/setup-models.sh`; set detector.labels_path otherwise)");
  std::ostringstream text;
  text << in.rdbuf();
  auto map = parse_label_map(text.str());
  if (map.empty()) throw DetectorError("labels file '" + path + "' names no class");
  return map;
}

}  // namespace semvtr::detail
