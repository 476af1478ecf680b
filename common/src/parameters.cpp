// parameters.cpp: see parameters.hpp.
#include "phm/common/parameters.hpp"

#include <algorithm>
#include <climits>
#include <sstream>

namespace phm::service {

namespace {

// Optimal string alignment distance (Levenshtein with adjacent transpositions): a typo's distance.
std::size_t typo_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

std::string kebab_flag(const std::string& key) {
  std::string f = "--" + key;
  std::replace(f.begin(), f.end(), '_', '-');
  return f;
}

// A command-line value for a key whose type is not known to be a string: JSON if it parses, else text.
nlohmann::json parse_or_text(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  return j.is_discarded() ? nlohmann::json(text) : j;
}

std::string cell(std::string s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else
      out += c;
  }
  return out;
}

struct ObjectEntry final : Parameters::Entry {
  std::function<std::string(const nlohmann::json&)> reader;
  void read(const nlohmann::json& v) override {
    if (!v.is_object()) throw ConfigError("configuration key '" + info.key + "' must be an object");
    const std::string why = reader(v);
    if (!why.empty()) throw ConfigError("configuration key '" + info.key + "': " + why);
  }
  nlohmann::json from_text(const std::vector<std::string>& values) const override {
    return parse_or_text(values.empty() ? std::string() : values.back());
  }
  std::optional<std::string> check() const override { return std::nullopt; }
};

}  // namespace

std::vector<std::string> keys_of(const nlohmann::json& object, std::vector<std::string> extra) {
  for (const auto& [k, v] : object.items()) extra.push_back(k);
  return extra;
}

std::optional<std::string> nearest_key(std::string_view key, const std::vector<std::string>& known) {
  std::optional<std::string> best;
  std::size_t best_d = std::max<std::size_t>(2, key.size() / 3) + 1;  // farther than this is not a typo
  for (const std::string& k : known) {
    const std::size_t d = typo_distance(key, k);
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return best;
}

Parameters::~Parameters() = default;

Parameters::Entry& Parameters::declare(std::unique_ptr<Entry> e) {
  if (find(e->info.key) != nullptr) throw std::logic_error("parameter '" + e->info.key + "' declared twice");
  if (e->info.flag.empty() && e->info.type != "object") e->info.flag = kebab_flag(e->info.key);
  entries_.push_back(std::move(e));
  return *entries_.back();
}

Parameters::Entry* Parameters::find(std::string_view key) const {
  for (const auto& e : entries_) {
    if (e->info.key == key) return e.get();
  }
  return nullptr;
}

void Parameters::add_object(std::string key, std::function<std::string(const nlohmann::json&)> read, std::string doc,
                            std::vector<std::string> members) {
  auto e = std::make_unique<ObjectEntry>();
  e->members = std::move(members);
  e->info.key = std::move(key);
  e->info.type = "object";
  e->info.default_text = "{}";
  e->info.doc = std::move(doc);
  e->reader = std::move(read);
  declare(std::move(e));
}

void Parameters::alias(std::string flag, std::string key, std::string doc) {
  auto a = std::make_unique<Alias>();
  a->flag = std::move(flag);
  a->key = std::move(key);
  a->doc = std::move(doc);
  aliases_.push_back(std::move(a));
}

void Parameters::add_to(CLI::App& app) {
  for (auto& e : entries_) {
    if (e->info.flag.empty()) continue;
    const std::string desc = e->info.doc + " (key " + e->info.key + ")";
    if (e->cli_values == 0) {
      e->option = app.add_flag(e->info.flag, desc);
    } else {
      e->option = app.add_option(e->info.flag, e->cli, desc);
      if (e->cli_values < 0) {
        e->option->expected(1, INT_MAX);
      } else {
        e->option->expected(e->cli_values);
      }
      e->option->type_name(e->info.type == "strings" ? "STRING ..." : e->info.type == "string" ? "TEXT" : "VALUE");
    }
  }
  for (auto& a : aliases_) {
    a->option = app.add_option(a->flag, a->values, a->doc + " (key " + a->key + ")")->expected(1);
  }
  app.add_option("--set", set_values_, "KEY=VALUE: set any configuration key (dotted into an object: detector.kind=pf)")
      ->expected(1, INT_MAX)
      ->type_name("KEY=VALUE");
  app.add_flag("--config-keys", keys_requested_, "print the configuration keys (Markdown) and exit");
}

std::string Parameters::unknown_message(const std::vector<std::string>& keys, const std::vector<std::string>& known,
                                        std::string_view prefix) const {
  std::string msg;
  for (const std::string& k : keys) {
    msg += (msg.empty() ? "'" : ", '") + std::string(prefix) + k + "'";
    if (auto near = nearest_key(k, known)) msg += " (did you mean '" + std::string(prefix) + *near + "'?)";
  }
  return msg;
}

void Parameters::unknown(std::string_view key, std::string_view where) const {
  std::vector<std::string> known;
  for (const auto& e : entries_) known.push_back(e->info.key);
  throw ConfigError("unknown " + std::string(where) + " key " + unknown_message({std::string(key)}, known, "") + "; `" +
                    program_ + " --config-keys` lists the keys");
}

void Parameters::set_path(nlohmann::json& config, const std::string& dotted, const std::string& text) const {
  const std::size_t dot = dotted.find('.');
  const std::string top = dotted.substr(0, dot);
  const Entry* e = find(top);
  if (e == nullptr) unknown(top, "command-line");
  if (dot == std::string::npos) {
    config[top] = e->info.type == "string" ? nlohmann::json(text) : parse_or_text(text);
    return;
  }
  if (e->info.type != "object")
    throw ConfigError("configuration key '" + top + "' is not an object: cannot set '" + dotted + "'");
  nlohmann::json* node = &config[top];
  std::string rest = dotted.substr(dot + 1);
  for (;;) {
    if (node->is_null()) *node = nlohmann::json::object();
    if (!node->is_object()) throw ConfigError("cannot set '" + dotted + "': a part of it is not an object");
    const std::size_t d = rest.find('.');
    if (d == std::string::npos) {
      (*node)[rest] = parse_or_text(text);
      return;
    }
    node = &(*node)[rest.substr(0, d)];
    rest = rest.substr(d + 1);
  }
}

void Parameters::read_all(const nlohmann::json& config) {
  // Every unknown key is named at once, before anything is read.
  std::vector<std::string> unknown_keys, known;
  for (const auto& e : entries_) known.push_back(e->info.key);
  for (const auto& [key, value] : config.items()) {
    const Entry* e = find(key);
    if (e == nullptr) {
      unknown_keys.push_back(key);
    } else if (!e->members.empty() && value.is_object()) {
      std::vector<std::string> unknown_members;
      for (const auto& [member, v] : value.items()) {
        if (std::find(e->members.begin(), e->members.end(), member) == e->members.end())
          unknown_members.push_back(member);
      }
      if (!unknown_members.empty()) {
        throw ConfigError("unknown configuration key" + std::string(unknown_members.size() > 1 ? "s " : " ") +
                          unknown_message(unknown_members, e->members, key + "."));
      }
    }
  }
  if (!unknown_keys.empty()) {
    throw ConfigError("unknown configuration key" + std::string(unknown_keys.size() > 1 ? "s " : " ") +
                      unknown_message(unknown_keys, known, "") + "; `" + program_ + " --config-keys` lists the keys");
  }
  for (const auto& [key, value] : config.items()) {
    find(key)->read(value);
    given_.insert(key);
  }
  for (const auto& e : entries_) {
    if (auto why = e->check()) throw ConfigError("configuration key '" + e->info.key + "' " + *why);
  }
}

void Parameters::apply(const nlohmann::json& file, std::string_view file_name) {
  if (!file.is_object()) throw ConfigError("the configuration must be a JSON object");
  // The file on its own first: what it holds must be valid also where the command line overrides it.
  try {
    read_all(file);
  } catch (const ConfigError& e) {
    if (file_name.empty()) throw;
    throw ConfigError(std::string(file_name) + ": " + e.what());
  }
  // Then the command line over it: the flags, then the aliases, then --set (the last word wins).
  nlohmann::json config = file;
  for (const auto& e : entries_) {
    if (e->option != nullptr && e->option->count() > 0) config[e->info.key] = e->from_text(e->cli);
  }
  for (const auto& a : aliases_) {
    if (a->option != nullptr && a->option->count() > 0) set_path(config, a->key, a->values.back());
  }
  for (const std::string& kv : set_values_) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw ConfigError("--set takes KEY=VALUE, not '" + kv + "'");
    set_path(config, kv.substr(0, eq), kv.substr(eq + 1));
  }
  if (config != file) read_all(config);
}

bool Parameters::given(std::string_view key) const { return given_.find(key) != given_.end(); }

std::vector<ParameterInfo> Parameters::infos() const {
  std::vector<ParameterInfo> out;
  for (const auto& e : entries_) out.push_back(e->info);
  for (const auto& a : aliases_) out.push_back(ParameterInfo{a->key, a->flag, "", "", "", a->doc});
  return out;
}

std::string Parameters::key_table() const {
  std::ostringstream out;
  out << "| key | flag | type | default | allowed | meaning |\n|---|---|---|---|---|---|\n";
  const auto code = [](const std::string& s) { return s.empty() ? std::string() : "`" + cell(s) + "`"; };
  for (const ParameterInfo& i : infos()) {
    out << "| " << code(i.key) << " | " << code(i.flag) << " | " << i.type << " | " << code(i.default_text) << " | "
        << cell(i.range) << " | " << cell(i.doc) << " |\n";
  }
  return out.str();
}

}  // namespace phm::service
