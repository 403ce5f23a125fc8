// The hand-written message table against Parrot's XML in shared/arsdk-xml.
#include <catch2/catch.hpp>

#include <boost/property_tree/ptree.hpp>
#include <boost/property_tree/xml_parser.hpp>
#include <string>
#include <vector>

#include "semvtr/drone/bebop/messages.hpp"

using namespace semvtr::bebop;
namespace pt = boost::property_tree;

namespace {

pt::ptree load(const std::string& file) {
  pt::ptree tree;
  pt::read_xml(std::string(SEMVTR_SHARED_DIR) + "/arsdk-xml/" + file, tree);
  return tree;
}

const pt::ptree* child_named(const pt::ptree& parent, const char* tag, std::string_view name) {
  for (const auto& [key, node] : parent)
    if (key == tag && node.get<std::string>("<xmlattr>.name", "") == name) return &node;
  return nullptr;
}

int id_of(const pt::ptree& node) { return node.get<int>("<xmlattr>.id"); }

std::string arg_types(const pt::ptree& cmd) {
  std::string types;
  for (const auto& [key, node] : cmd)
    if (key == "arg") types += (types.empty() ? "" : " ") + node.get<std::string>("<xmlattr>.type");
  return types;
}

// The buffer the XML's buffer attribute means for this direction (fact sheet §6).
int expected_buffer(const pt::ptree& cmd, std::string_view klass) {
  const bool event = klass.find("State") != klass.npos || klass.find("Event") != klass.npos;
  const auto attr = cmd.get<std::string>("<xmlattr>.buffer", "ACK");
  if (attr == "NON_ACK") return event ? 127 : 10;
  if (attr == "HIGH_PRIO") return 12;
  return event ? 126 : 11;
}

std::vector<std::string> enum_names(const pt::ptree& cmd) {
  std::vector<std::string> names;
  for (const auto& [key, node] : cmd.get_child("arg"))
    if (key == "enum") names.push_back(node.get<std::string>("<xmlattr>.name"));
  return names;
}

const pt::ptree& find_cmd(const pt::ptree& project, std::string_view klass, std::string_view name) {
  const pt::ptree* c = child_named(project, "class", klass);
  REQUIRE(c);
  const pt::ptree* cmd = child_named(*c, "cmd", name);
  REQUIRE(cmd);
  return *cmd;
}

}  // namespace

TEST_CASE("every id, argument list and buffer in the table matches the XML", "[bebop][xml]") {
  for (const MessageSpec& m : message_table()) {
    const std::string file = std::string(m.legacy_only ? "legacy-branch/" : "") + std::string(m.project) + ".xml";
    INFO(m.project << "." << m.klass << "." << m.name << " in " << file);
    const pt::ptree tree = load(file);
    const pt::ptree& project = tree.get_child("project");
    CHECK(id_of(project) == m.id.project);
    const pt::ptree* klass = child_named(project, "class", m.klass);
    REQUIRE(klass);
    CHECK(id_of(*klass) == m.id.klass);
    const pt::ptree* cmd = child_named(*klass, "cmd", m.name);
    REQUIRE(cmd);
    CHECK(id_of(*cmd) == m.id.id);
    CHECK(arg_types(*cmd) == m.args);
    CHECK(expected_buffer(*cmd, m.klass) == m.buffer);
  }
}

TEST_CASE("the legacy-only messages really are missing from the master XML", "[bebop][xml]") {
  const pt::ptree tree = load("ardrone3.xml");
  const pt::ptree* piloting = child_named(tree.get_child("project"), "class", "Piloting");
  REQUIRE(piloting);
  CHECK(child_named(*piloting, "cmd", "FlatTrim") == nullptr);
}

TEST_CASE("the flying-state and alert enums follow the XML's order", "[bebop][xml]") {
  const pt::ptree tree = load("ardrone3.xml");
  const pt::ptree& project = tree.get_child("project");
  const auto flying = enum_names(find_cmd(project, "PilotingState", "FlyingStateChanged"));
  REQUIRE(flying.size() >= 9);
  CHECK(flying[static_cast<int>(FlyingStateCode::hovering)] == "hovering");
  CHECK(flying[static_cast<int>(FlyingStateCode::emergency)] == "emergency");
  CHECK(flying[static_cast<int>(FlyingStateCode::motor_ramping)] == "motor_ramping");
  CHECK(flying[static_cast<int>(FlyingStateCode::emergency_landing)] == "emergency_landing");
  const auto alerts = enum_names(find_cmd(project, "PilotingState", "AlertStateChanged"));
  REQUIRE(alerts.size() >= 9);
  CHECK(alerts[static_cast<int>(AlertCode::cut_out)] == "cut_out");
  CHECK(alerts[static_cast<int>(AlertCode::low_battery)] == "low_battery");
  CHECK(alerts[static_cast<int>(AlertCode::too_much_angle)] == "too_much_angle");
  CHECK(alerts[static_cast<int>(AlertCode::almost_empty_battery)] == "almost_empty_battery");
  const auto video = enum_names(find_cmd(project, "MediaStreamingState", "VideoEnableChanged"));
  REQUIRE(video.size() >= 3);
  CHECK(video[static_cast<int>(VideoStateCode::disabled)] == "disabled");
}
