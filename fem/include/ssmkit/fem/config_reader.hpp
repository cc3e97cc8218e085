// Reading a YAML config (data/configs/*.yaml): one reader for every section of the file, the
// model fem builds (model_config.hpp), a user's model given by files (user_model.hpp) and the
// sections of the commands (`ssm:`, `solver:`, `control:`). Its rules:
//  - the text is parsed once and its "key.path=value" overrides (the CLI's --set) are applied
//    once, to the tree every section reader reads (ConfigTree);
//  - a key given twice in one mapping is an error naming the key and both lines (a YAML parser
//    silently keeps one of them);
//  - every key read is checked: unknown keys, wrong types and bad values throw ssmkit::Error
//    "file:line: key = value: expectation" ("file (--set): ..." for a key an override set);
//  - a key with no value (`key:`, `key: ~`, --set key=null) is not given: it keeps its default;
//  - a value is quoted in at most 80 characters whatever its size (a long list, an
//    alias-expanded or self-referencing tree `&g [*g]`), and aliases are never expanded;
//  - a name chosen from a fixed set (an enum: damping type, mesh diagonal, style, backend) is
//    read by choice(), which names the alternatives when the name is not one of them.
#pragma once

#include <ssmkit/core/error.hpp>

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ssmkit::fem {

/// A config after its overrides: what every reader of the file's sections reads.
struct ConfigTree {
  std::string source;                   ///< the file, as named in messages (a user's model's files are relative to its folder)
  YAML::Node root;                      ///< a mapping
  std::vector<std::string> overridden;  ///< the key paths the overrides set, in their order
  /// True when the root holds `model:`: a user's model given by files (user_model.hpp).
  [[nodiscard]] bool is_user_model() const;
};

/// Parses yaml_text (source names it in messages) and applies `overrides`, each "key.path=value"
/// with a YAML scalar or flow value (intermediate sections are created). Throws ssmkit::Error for
/// unparsable YAML, an empty text, a root that is not a mapping, a key given twice in one mapping
/// (anywhere in the file, before the overrides) or a malformed override.
ConfigTree parse_config(const std::string& yaml_text, const std::string& source, const std::vector<std::string>& overrides = {});
/// The same for the file at `path` (named in messages as given).
ConfigTree load_config(const std::string& path, const std::vector<std::string>& overrides = {});

namespace detail {
/// "a, b, c".
std::string join(const std::vector<std::string>& names);
/// "a", "a or b", "a, b or c".
std::string alternatives(const std::vector<std::string>& names);
}  // namespace detail

/// The value among `values` whose to_string() is `name` (the names configs and the CLI use), or none.
template <class E>
std::optional<E> named(std::string_view name, std::initializer_list<E> values) {
  for (const E value : values)
    if (to_string(value) == name) return value;
  return std::nullopt;
}

/// Reads the keys of one ConfigTree. Each read names the key by its full path ("ssm.forcing.eps",
/// "actuators[0].x"), returns `fallback` when the key is not given, and records where the key was
/// given (origins) for the messages of checks made after reading (ModelConfig::validate).
class ConfigReader {
 public:
  /// origins: key -> "file:12" or "file (--set)" for each key read, filled as keys are read.
  ConfigReader(const ConfigTree& config, std::map<std::string, std::string>& origins)
      : config_(config), origins_(&origins) {}
  explicit ConfigReader(const ConfigTree& config) : config_(config), origins_(&own_origins_) {}
  // The reader keeps a reference to the tree: a temporary one would not outlive it.
  ConfigReader(ConfigTree&&, std::map<std::string, std::string>&) = delete;
  explicit ConfigReader(ConfigTree&&) = delete;
  ConfigReader(const ConfigReader&) = delete;
  ConfigReader& operator=(const ConfigReader&) = delete;

  /// Present with a value (an absent key or an explicit null is not given).
  [[nodiscard]] static bool given(const YAML::Node& node) { return node.IsDefined() && !node.IsNull(); }
  /// "file:12" for a node read from the file, "file (--set)" for a key an override set, "file" otherwise.
  [[nodiscard]] std::string origin(const YAML::Node& node, const std::string& key) const;
  /// Throws ssmkit::Error "origin: key = value: expected".
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& value, const std::string& expected) const;
  /// fail(node, key, show(node), expected) unless ok.
  void require(bool ok, const YAML::Node& node, const std::string& key, const std::string& expected) const {
    if (!ok) fail(node, key, show(node), expected);
  }
  /// A node as flow text cut after 80 characters ("(empty)" for a missing or null node).
  [[nodiscard]] static std::string show(const YAML::Node& node);

  /// node must be a mapping whose keys are plain names from `allowed`; key "(root)" names the root.
  void require_map(const YAML::Node& node, const std::string& key, const std::set<std::string>& allowed) const;

  [[nodiscard]] double real(const YAML::Node& node, const std::string& key, double fallback, const std::string& expected = "need a number") const {
    return scalar<double>(node, key, fallback, expected);
  }
  [[nodiscard]] int integer(const YAML::Node& node, const std::string& key, int fallback, const std::string& expected = "need an integer") const {
    return scalar<int>(node, key, fallback, expected);
  }
  [[nodiscard]] bool boolean(const YAML::Node& node, const std::string& key, bool fallback, const std::string& expected = "need true or false") const {
    return scalar<bool>(node, key, fallback, expected);
  }
  [[nodiscard]] std::string text(const YAML::Node& node, const std::string& key, const std::string& fallback,
                                 const std::string& expected = "need a string") const {
    return scalar<std::string>(node, key, fallback, expected);
  }
  /// A list of scalars ([] is the empty list); an element that is not one names "key[i]".
  [[nodiscard]] std::vector<double> reals(const YAML::Node& node, const std::string& key, std::vector<double> fallback,
                                          const std::string& expected) const {
    return list<double>(node, key, std::move(fallback), expected);
  }
  [[nodiscard]] std::vector<int> integers(const YAML::Node& node, const std::string& key, std::vector<int> fallback,
                                          const std::string& expected) const {
    return list<int>(node, key, std::move(fallback), expected);
  }
  [[nodiscard]] std::vector<std::string> texts(const YAML::Node& node, const std::string& key, std::vector<std::string> fallback,
                                               const std::string& expected) const {
    return list<std::string>(node, key, std::move(fallback), expected);
  }

  /// One of `values`, named in the config by to_string(value); anything else fails with
  /// "need a, b or c".
  template <class E>
  [[nodiscard]] E choice(const YAML::Node& node, const std::string& key, E fallback, std::initializer_list<E> values) const {
    if (!given(node)) return fallback;
    const std::string name = text(node, key, "");
    if (const std::optional<E> value = named(name, values)) return *value;
    std::vector<std::string> names;
    for (const E v : values) names.push_back(to_string(v));
    fail(node, key, name, "need " + detail::alternatives(names));
  }
  /// The same with the names spelled out (a config's name that is not the value's to_string()).
  template <class E>
  [[nodiscard]] E choice(const YAML::Node& node, const std::string& key, E fallback,
                         std::initializer_list<std::pair<std::string_view, E>> names) const {
    if (!given(node)) return fallback;
    const std::string name = text(node, key, "");
    std::vector<std::string> spelled;
    for (const auto& [n, value] : names) {
      if (n == name) return value;
      spelled.emplace_back(n);
    }
    fail(node, key, name, "need " + detail::alternatives(spelled));
  }

  /// Records where `key` was given.
  void record(const YAML::Node& node, const std::string& key) const { (*origins_)[key] = origin(node, key); }
  /// The origins recorded so far.
  [[nodiscard]] const std::map<std::string, std::string>& origins() const { return *origins_; }

 private:
  template <class T>
  T scalar(const YAML::Node& node, const std::string& key, T fallback, const std::string& expected) const {
    if (!given(node)) return fallback;
    if (node.IsScalar()) {
      try {
        T value = node.as<T>();
        record(node, key);
        return value;
      } catch (const YAML::Exception&) {
      }
    }
    fail(node, key, show(node), expected);
  }
  template <class T>
  std::vector<T> list(const YAML::Node& node, const std::string& key, std::vector<T> fallback, const std::string& expected) const {
    if (!given(node)) return fallback;
    if (!node.IsSequence()) fail(node, key, show(node), expected);
    std::vector<T> values;
    for (std::size_t i = 0; i < node.size(); ++i) {
      const YAML::Node item = node[i];
      const std::string item_key = key + "[" + std::to_string(i) + "]";
      if (!given(item) || !item.IsScalar()) fail(item, item_key, show(item), expected);
      try {
        values.push_back(item.as<T>());
      } catch (const YAML::Exception&) {
        fail(item, item_key, show(item), expected);
      }
    }
    record(node, key);
    return values;
  }

  const ConfigTree& config_;
  std::map<std::string, std::string> own_origins_;
  std::map<std::string, std::string>* origins_;
};

/// read() with a yaml-cpp failure the reader did not foresee turned into an ssmkit::Error naming
/// the file and line (the readers check shapes first, so this is a last line of defence).
template <class Read>
auto read_config(const ConfigTree& config, Read&& read) {
  try {
    return read();
  } catch (const YAML::Exception& e) {
    throw Error(config.source + ":" + std::to_string(e.mark.is_null() ? 1 : e.mark.line + 1) + ": YAML", "(unexpected structure)", e.msg);
  }
}

}  // namespace ssmkit::fem
