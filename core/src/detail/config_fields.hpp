#pragma once
// A configuration section kept as one list of its fields: `visit(section, f)` calls
// f(key, field, range) for each field once, and reading from JSON and writing back both walk it.

#include <nlohmann/json.hpp>

#include "semvtr/core/json_reader.hpp"

namespace semvtr::detail {

// Reads the fields `visit` lists from the object `r` into `section`; an unknown key is refused.
template <class Section, class Visit> void read_fields(const JsonReader& r, Section& section, Visit visit) {
  r.object();
  visit(section, [&](const char* key, auto& field, Range range) { r.read(key, field, range); });
  r.reject_unknown();
}

// The fields `visit` lists as a JSON object (a copy of the section: visit walks mutable fields).
template <class Section, class Visit> nlohmann::json fields_json(Section section, Visit visit) {
  nlohmann::json out = nlohmann::json::object();
  visit(section, [&](const char* key, auto& field, Range) { out[key] = field; });
  return out;
}

}  // namespace semvtr::detail
