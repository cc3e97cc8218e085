// A section of a command's YAML config (ssm:, control:): unknown keys are errors naming the file
// and the key; get() reads a value or throws naming the key, the value and what was expected.
#pragma once

#include <ssmkit/core/error.hpp>

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>

namespace ssmkit::cli {

class Section {
 public:
  Section(const YAML::Node& node, std::string key, std::string source, std::set<std::string> allowed)
      : node_(node), key_(std::move(key)), source_(std::move(source)) {
    if (!node_.IsDefined() || node_.IsNull()) return;
    if (!node_.IsMap()) fail("", "a map of keys");
    for (const auto& item : node_) {
      const auto name = item.first.as<std::string>();
      if (!allowed.count(name)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        throw Error(source_ + ": " + key_ + "." + name, "(unknown key)", "one of {" + list + "}");
      }
    }
  }
  bool has(const char* name) const { return node_.IsDefined() && node_.IsMap() && node_[name].IsDefined() && !node_[name].IsNull(); }
  YAML::Node operator[](const char* name) const { return node_.IsDefined() && node_.IsMap() ? node_[name] : YAML::Node(); }

  template <class T>
  T get(const char* name, T fallback, const char* expected) const {
    if (!has(name)) return fallback;
    try {
      return node_[name].as<T>();
    } catch (const YAML::Exception&) {
      throw Error(source_ + ": " + key_ + "." + name, show(node_[name]), expected);
    }
  }
  [[noreturn]] void fail(const std::string& name, const std::string& expected) const {
    throw Error(source_ + ": " + key_ + (name.empty() ? "" : "." + name), show(name.empty() ? node_ : node_[name]), expected);
  }
  void require(bool ok, const char* name, const std::string& expected) const {
    if (!ok) fail(name, expected);
  }

 private:
  static std::string show(const YAML::Node& node) {
    YAML::Emitter out;
    out << YAML::Flow << node;
    return out.c_str();
  }
  YAML::Node node_;
  std::string key_, source_;
};


}  // namespace ssmkit::cli
