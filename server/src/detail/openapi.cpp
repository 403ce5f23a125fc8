// The OpenAPI 3 document of the REST API, made from the routes the server serves (tests/server
// checks it lists exactly those).
#include "detail/api.hpp"
#include "detail/wire_codec.hpp"

#include <cctype>

namespace semvtr::server::detail {

using nlohmann::json;

namespace {

// The parts that do not depend on the routes.
json skeleton() {
  return json::parse(R"openapi({
 "openapi": "3.0.3",
 "info": {
  "title": "semvtr operator server",
  "version": "0.1.0",
  "description": "Semantic visual teach and repeat. Errors are {\"error\": {\"code\", \"message\"}}. See docs/api.md for the stream messages."
 },
 "servers": [{"url": "http://127.0.0.1:8080"}],
 "paths": {},
 "components": {
  "securitySchemes": {
   "bearer": {"type": "http", "scheme": "bearer"},
   "cookie": {"type": "apiKey", "in": "cookie", "name": "semvtr_token"}
  },
  "schemas": {
   "Error": {
    "type": "object", "required": ["error"],
    "properties": {"error": {"type": "object", "required": ["code", "message"],
                             "properties": {"code": {"type": "string"}, "message": {"type": "string"}}}}
   }
  },
  "responses": {
   "Error": {"description": "An error", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Error"}}}}
  }
 }
})openapi");
}

// The path's parameters, by name: a route id, a keyframe index.
json path_parameters(const std::string& pattern) {
  json out = json::array();
  for (std::size_t open = pattern.find('{'); open != std::string::npos; open = pattern.find('{', open + 1)) {
    const std::string name = pattern.substr(open + 1, pattern.find('}', open) - open - 1);
    const json schema = name == "k" ? json{{"type", "integer"}, {"minimum", 0}}
                                    : json{{"type", "string"}, {"pattern", "^[A-Za-z0-9_-][A-Za-z0-9_.-]{0,63}$"}};
    out.push_back({{"name", name}, {"in", "path"}, {"required", true}, {"schema", schema}});
  }
  return out;
}

json operation(const RouteSpec& route) {
  const RouteDoc& doc = route.doc;
  const json error = {{"$ref", "#/components/responses/Error"}};
  json op = {{"summary", doc.summary},
             {"security", json::array({{{"bearer", json::array()}}, {{"cookie", json::array()}}})},
             {"x-role", to_string(route.role)}};
  json parameters = path_parameters(route.pattern);
  for (const auto& [name, schema] : doc.query)
    parameters.push_back({{"name", name}, {"in", "query"}, {"required", false}, {"schema", schema}});
  if (!parameters.empty()) op["parameters"] = parameters;
  if (!doc.body.is_null())
    op["requestBody"] = {{"required", true}, {"content", {{"application/json", {{"schema", doc.body}}}}}};
  json success = {{"description", doc.description}};
  if (doc.content_type == "application/json")
    success["content"] = {{doc.content_type, {{"schema", {{"type", "object"}}}}}};
  else if (!doc.content_type.empty())
    success["content"] = {{doc.content_type, json::object()}};
  json responses = {{std::to_string(doc.status), success}, {"401", error}, {"403", error}};
  for (int status : doc.errors) responses[std::to_string(status)] = error;
  op["responses"] = responses;
  return op;
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

std::string openapi_document(const std::vector<RouteSpec>& routes) {
  json doc = skeleton();
  for (const auto& route : routes) doc["paths"][route.pattern][lower(route.method)] = operation(route);
  return dump(doc, 1);
}

}  // namespace semvtr::server::detail
