// parameters.hpp: the parameters an executable declares, read once from its JSON configuration file and
// its command line (in the spirit of rclcpp's declare_parameter).
//
// Each parameter is declared once: its configuration key, the variable it sets (which holds the default),
// one line of doc, a range or a set of choices. From that one declaration come
//   - the key in the --config file: an unknown key is a configuration error naming the nearest known key
//     (exit 78), a wrong type or a value out of range is one naming the key;
//   - its command-line flag (`--` and the key with '-' for '_', unless declared otherwise);
//   - `--set KEY=VALUE` for any key, `KEY` dotted into an object parameter (`--set detector.kind=pf`);
//   - the key table of the docs (`--config-keys` prints it; a test compares it with docs/services/).
// Precedence: the declared default, then the file, then the command line. Every value, from wherever it
// comes, goes through the same typed read and the same check.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace phm::service {

// A configuration the service cannot run with (bad file, bad value): exit 78, no restart.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One row of an executable's key table.
struct ParameterInfo {
  std::string key;           // the JSON key
  std::string flag;          // its command-line flag, "" for none
  std::string type;          // string, integer, number, boolean, strings, object
  std::string default_text;  // the default as JSON text (or a phrase, e.g. "per feature")
  std::string range;         // allowed values, "" for any of the type
  std::string doc;           // one line
};

// The keys of a JSON object (a core's JSON form of its default configuration), and `extra` ones.
std::vector<std::string> keys_of(const nlohmann::json& object, std::vector<std::string> extra = {});

// The key of an unknown parameter and, when one is close enough to be a typo of it, the nearest known key.
std::optional<std::string> nearest_key(std::string_view key, const std::vector<std::string>& known);

class Parameters {
 public:
  struct Entry;  // one declaration (below: implementation)
  // A check of a value: nullopt if it is allowed, else why not.
  template <typename T>
  using Check = std::function<std::optional<std::string>(const T&)>;

  // Returned by add() to refine a declaration.
  template <typename T>
  class Declaration {
   public:
    // Inclusive bounds (numbers).
    Declaration& range(T lo, T hi);
    // One of these (strings).
    Declaration& choices(std::vector<std::string> allowed);
    // Any other rule; `text` is the table's range column.
    Declaration& check(Check<T> fn, std::string text);
    // The command-line flag, e.g. "--heartbeat"; "" for none.
    Declaration& flag(std::string name);
    // How many values the flag takes (lists; default: one or more).
    Declaration& values(int count);
    // What the table shows as the default when the variable's value is not it (e.g. "per feature").
    Declaration& default_text(std::string text);

   private:
    friend class Parameters;
    explicit Declaration(Entry& e) : entry_(e) {}
    Entry& entry_;
  };

  explicit Parameters(std::string program) : program_(std::move(program)) {}
  Parameters(const Parameters&) = delete;
  Parameters& operator=(const Parameters&) = delete;
  ~Parameters();

  // Declares `key`, read into `target` (std::string, bool, int32_t, uint32_t, uint64_t, std::size_t,
  // double or std::vector<std::string>); `target`'s value now is the default.
  template <typename T>
  Declaration<T> add(std::string key, T& target, std::string doc);
  // Declares an object-valued key read by `read` (a core's own parser): `read` throws ConfigError or returns
  // the parser's error text ("" when it took the object). `members`: the object's keys (typically those of
  // the core's JSON form of its default), so that an unknown one is named with the nearest, as at the top.
  void add_object(std::string key, std::function<std::string(const nlohmann::json&)> read, std::string doc,
                  std::vector<std::string> members);
  // A flag that sets a (dotted) key: `alias("--detector", "detector.kind", ...)` is `--set detector.kind=`.
  void alias(std::string flag, std::string key, std::string doc);

  // Adds every declared flag, `--set` and `--config-keys` to `app`.
  void add_to(CLI::App& app);
  // --config-keys was given: print key_table() and exit 0.
  bool keys_requested() const noexcept { return keys_requested_; }

  // Reads `file` (a JSON object: the --config file, or {}) and then the command line's values (add_to, after
  // parsing) over it into the declared variables. The file must be valid on its own, also in a key the
  // command line overrides. Throws ConfigError (prefixed with `file_name` for what is wrong in the file): an
  // unknown key (with the nearest known one), a wrong type, a value out of range, a --set without '='.
  void apply(const nlohmann::json& file, std::string_view file_name = "");
  // The key was in the file or on the command line (after apply).
  bool given(std::string_view key) const;

  std::vector<ParameterInfo> infos() const;
  // The Markdown key table of the docs: | key | flag | type | default | range | meaning |.
  std::string key_table() const;
  const std::string& program() const { return program_; }

 private:
  Entry& declare(std::unique_ptr<Entry> e);
  // Reads every key of `config` and checks every declaration; throws ConfigError.
  void read_all(const nlohmann::json& config);
  Entry* find(std::string_view key) const;
  // The message for keys nobody declared, each with its nearest known one.
  std::string unknown_message(const std::vector<std::string>& keys, const std::vector<std::string>& known,
                              std::string_view prefix) const;
  [[noreturn]] void unknown(std::string_view key, std::string_view where) const;
  void set_path(nlohmann::json& config, const std::string& dotted, const std::string& text) const;

  std::string program_;
  std::vector<std::unique_ptr<Entry>> entries_;
  struct Alias {
    std::string flag, key, doc;
    std::vector<std::string> values;
    CLI::Option* option = nullptr;
  };
  std::vector<std::unique_ptr<Alias>> aliases_;
  std::vector<std::string> set_values_;
  std::set<std::string, std::less<>> given_;
  bool keys_requested_ = false;
};

// ---- implementation of the templates ---------------------------------------------------------------------

struct Parameters::Entry {
  ParameterInfo info;
  int cli_values = 1;            // values the flag takes: 0 a boolean flag, -1 one or more
  std::vector<std::string> cli;  // the flag's values, after parsing
  CLI::Option* option = nullptr;
  std::vector<std::string> members;  // an object's keys (add_object)
  virtual ~Entry() = default;
  // Reads `v` into the variable; throws ConfigError naming the key.
  virtual void read(const nlohmann::json& v) = 0;
  // The command line's values as the JSON value read() takes.
  virtual nlohmann::json from_text(const std::vector<std::string>& values) const = 0;
  // The checks over the variable's value.
  virtual std::optional<std::string> check() const = 0;
};

namespace detail {
template <typename T>
inline constexpr bool kSupported = std::is_same_v<T, std::string> || std::is_same_v<T, bool> ||
                                   std::is_same_v<T, int32_t> || std::is_same_v<T, uint32_t> ||
                                   std::is_same_v<T, uint64_t> || std::is_same_v<T, std::size_t> ||
                                   std::is_same_v<T, double> || std::is_same_v<T, std::vector<std::string>>;

template <typename T>
const char* type_name() {
  if constexpr (std::is_same_v<T, std::string>)
    return "string";
  else if constexpr (std::is_same_v<T, bool>)
    return "boolean";
  else if constexpr (std::is_same_v<T, double>)
    return "number";
  else if constexpr (std::is_same_v<T, std::vector<std::string>>)
    return "strings";
  else
    return "integer";
}

// The JSON value's T, or a message why it is not one (types are strict: 1.5 is not an integer, "1" not a number).
template <typename T>
std::optional<std::string> read_value(const nlohmann::json& v, T& out) {
  if constexpr (std::is_same_v<T, std::string>) {
    if (!v.is_string()) return "must be a string";
    out = v.get<std::string>();
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) return "must be true or false";
    out = v.get<bool>();
  } else if constexpr (std::is_same_v<T, double>) {
    if (!v.is_number()) return "must be a number";
    out = v.get<double>();
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    if (!v.is_array()) return "must be a list of strings";
    std::vector<std::string> r;
    for (const auto& x : v) {
      if (!x.is_string()) return "must be a list of strings";
      r.push_back(x.get<std::string>());
    }
    out = std::move(r);
  } else {
    if (!v.is_number_integer()) return "must be an integer";
    if (v.is_number_unsigned()) {
      const auto u = v.get<uint64_t>();
      if (u > static_cast<uint64_t>(std::numeric_limits<T>::max())) return "is too large";
      out = static_cast<T>(u);
    } else {
      const auto s = v.get<int64_t>();
      if (s < static_cast<int64_t>(std::numeric_limits<T>::min()) ||
          (s > 0 && static_cast<uint64_t>(s) > static_cast<uint64_t>(std::numeric_limits<T>::max()))) {
        return std::is_signed_v<T> ? "is out of the integer's range" : "must not be negative";
      }
      out = static_cast<T>(s);
    }
  }
  return std::nullopt;
}

template <typename T>
std::string json_text(const T& v) {
  return nlohmann::json(v).dump();
}

template <typename T>
struct TypedEntry final : Parameters::Entry {
  T* target;
  std::vector<Parameters::Check<T>> checks;
  explicit TypedEntry(T* t) : target(t) {}
  void read(const nlohmann::json& v) override;
  nlohmann::json from_text(const std::vector<std::string>& values) const override {
    if constexpr (std::is_same_v<T, std::string>) {
      return values.empty() ? nlohmann::json("") : nlohmann::json(values.back());
    } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      return nlohmann::json(values);
    } else if constexpr (std::is_same_v<T, bool>) {
      return true;  // a boolean's flag takes no value
    } else {
      // A number on the command line is read as JSON, then typed as the file's value is.
      const std::string text = values.empty() ? std::string() : values.back();
      nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
      return j.is_discarded() ? nlohmann::json(text) : j;
    }
  }
  std::optional<std::string> check() const override {
    for (const auto& c : checks) {
      if (auto why = c(*target)) return why;
    }
    return std::nullopt;
  }
};
template <typename T>
void TypedEntry<T>::read(const nlohmann::json& v) {
  if (auto why = read_value(v, *target)) throw ConfigError("configuration key '" + info.key + "' " + *why);
}
}  // namespace detail

template <typename T>
Parameters::Declaration<T> Parameters::add(std::string key, T& target, std::string doc) {
  static_assert(detail::kSupported<T>, "a declared parameter's type must be one of those Parameters::add lists");
  auto e = std::make_unique<detail::TypedEntry<T>>(&target);
  e->info.key = std::move(key);
  e->info.type = detail::type_name<T>();
  e->info.default_text = detail::json_text(target);
  e->info.doc = std::move(doc);
  if constexpr (std::is_same_v<T, bool>) e->cli_values = 0;
  if constexpr (std::is_same_v<T, std::vector<std::string>>) e->cli_values = -1;
  return Declaration<T>(declare(std::move(e)));
}

template <typename T>
Parameters::Declaration<T>& Parameters::Declaration<T>::range(T lo, T hi) {
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>, "range() is for numbers");
  auto text = detail::json_text(lo) + " … " + detail::json_text(hi);
  return check(
      [lo, hi, text](const T& v) -> std::optional<std::string> {
        if (!(v >= lo && v <= hi)) return "must be in " + text + ", not " + detail::json_text(v);
        return std::nullopt;
      },
      text);
}

template <typename T>
Parameters::Declaration<T>& Parameters::Declaration<T>::choices(std::vector<std::string> allowed) {
  static_assert(std::is_same_v<T, std::string>, "choices() is for strings");
  std::string text;
  for (const auto& a : allowed) text += (text.empty() ? "" : ", ") + ("`" + a + "`");
  return check(
      [allowed, text](const T& v) -> std::optional<std::string> {
        for (const auto& a : allowed) {
          if (v == a) return std::nullopt;
        }
        return "must be one of " + text + ", not \"" + v + "\"";
      },
      text);
}

template <typename T>
Parameters::Declaration<T>& Parameters::Declaration<T>::check(Check<T> fn, std::string text) {
  static_cast<detail::TypedEntry<T>&>(entry_).checks.push_back(std::move(fn));
  entry_.info.range = entry_.info.range.empty() ? std::move(text) : entry_.info.range + "; " + text;
  return *this;
}

template <typename T>
Parameters::Declaration<T>& Parameters::Declaration<T>::flag(std::string name) {
  entry_.info.flag = std::move(name);
  return *this;
}

template <typename T>
Parameters::Declaration<T>& Parameters::Declaration<T>::values(int count) {
  entry_.cli_values = count;
  return *this;
}

template <typename T>
Parameters::Declaration<T>& Parameters::Declaration<T>::default_text(std::string text) {
  entry_.info.default_text = std::move(text);
  return *this;
}

}  // namespace phm::service
