// scenario.cpp: see scenario.hpp.
#include "phm/ema_sim/scenario.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace phm::ema_sim {

namespace {

// A refused line; parse_scenario turns it into its Result.
struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

[[noreturn]] void fail(const std::string& src, int line, const std::string& what) {
  throw ScenarioError(src + ":" + std::to_string(line) + ": " + what);
}

double number(const std::string& src, int line, const std::string& key, const std::string& v, double lo, double hi) {
  std::size_t used = 0;
  double x = 0.0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    fail(src, line, key + ": '" + v + "' is not a number");
  }
  if (used != v.size()) fail(src, line, key + ": '" + v + "' is not a number");
  if (!std::isfinite(x) || x < lo || x > hi) {
    char range[64];
    std::snprintf(range, sizeof range, "[%g, %g]", lo, hi);
    fail(src, line, key + " = " + v + " is outside " + range);
  }
  return x;
}

}  // namespace

const ActuatorScenario* Scenario::find(const std::string& id) const {
  for (const ActuatorScenario& a : actuators) {
    if (a.id == id) return &a;
  }
  return nullptr;
}

namespace {

Scenario parse_or_throw(const std::string& text, const std::string& src) {
  Scenario s;
  s.name = src;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  ActuatorScenario* current = nullptr;
  std::set<std::string> seen_keys;
  while (std::getline(in, raw)) {
    ++line;
    const std::string l = trim(raw.substr(0, raw.find('#')));
    if (l.empty()) continue;
    if (l.front() == '[') {
      if (l.back() != ']') fail(src, line, "section header must end with ']'");
      const std::string inner = trim(l.substr(1, l.size() - 2));
      if (inner.rfind("actuator ", 0) != 0) fail(src, line, "unknown section '" + inner + "' (expected [actuator ID])");
      const std::string id = trim(inner.substr(9));
      if (id.empty() || id.size() > 63) fail(src, line, "actuator id must have 1 to 63 characters");
      if (s.find(id)) fail(src, line, "actuator '" + id + "' defined twice");
      ActuatorScenario a;
      a.id = id;
      s.actuators.push_back(a);
      current = &s.actuators.back();
      seen_keys.clear();
      continue;
    }
    const auto eq = l.find('=');
    if (eq == std::string::npos) fail(src, line, "expected 'key = value'");
    const std::string key = trim(l.substr(0, eq));
    const std::string value = trim(l.substr(eq + 1));
    if (value.empty()) fail(src, line, key + ": missing value");
    if (!seen_keys.insert(key).second) fail(src, line, "'" + key + "' given twice");
    if (current == nullptr) {
      if (key == "seed") {
        s.seed = static_cast<uint64_t>(number(src, line, key, value, 0, 9.007199254740992e15));
      } else if (key == "surface") {
        if (value.size() > 63) fail(src, line, "surface id longer than 63 characters");
        s.surface = value;
      } else {
        fail(src, line, "unknown key '" + key + "' (expected seed or surface before the first [actuator])");
      }
      continue;
    }
    if (key == "fault_phase") {
      if (value == "a")
        current->fault_phase = 0;
      else if (value == "b")
        current->fault_phase = 1;
      else if (value == "c")
        current->fault_phase = 2;
      else if (value == "none")
        current->fault_phase.reset();
      else
        fail(src, line, "fault_phase must be a, b, c or none, not '" + value + "'");
    } else if (key == "degradation_speed") {
      current->degradation_speed = number(src, line, key, value, 0.0, 100.0);
    } else if (key == "initial_fault_ratio") {
      current->initial_fault_ratio = number(src, line, key, value, 1e-9, 0.5);
    } else if (key == "magnet_health") {
      current->magnet_health = number(src, line, key, value, 0.3, 1.0);
    } else if (key == "efficiency_factor") {
      current->efficiency_factor = number(src, line, key, value, 0.3, 1.0);
    } else {
      fail(src, line, "unknown key '" + key + "' in [actuator " + current->id + "]");
    }
  }
  if (s.actuators.empty()) fail(src, line, "no [actuator ID] section");
  return s;
}

}  // namespace

util::Result<Scenario> parse_scenario(const std::string& text, const std::string& src) {
  try {
    return parse_or_throw(text, src);
  } catch (const ScenarioError& e) {
    return util::Result<Scenario>::failure(e.what());
  }
}

util::Result<Scenario> load_scenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) return util::Result<Scenario>::failure(path + ": cannot open");
  std::stringstream buf;
  buf << in.rdbuf();
  return parse_scenario(buf.str(), path);
}

}  // namespace phm::ema_sim
