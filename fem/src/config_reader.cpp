#include <ssmkit/fem/config_reader.hpp>

#include <ssmkit/fem/model_config.hpp>

#include <sstream>
#include <tuple>

namespace ssmkit::fem {

namespace {

constexpr std::size_t kShown = 80;

// True when `key` is `prefix` or lies inside it ("actuators[0].x" inside "actuators").
bool inside(const std::string& key, const std::string& prefix) {
  if (key.rfind(prefix, 0) != 0) return false;
  return key.size() == prefix.size() || key[prefix.size()] == '.' || key[prefix.size()] == '[';
}

// "[i]" (built by appending: GCC 12 warns falsely about "[" + std::string).
std::string index_text(std::size_t i) {
  std::string s(1, '[');
  s += std::to_string(i);
  s += ']';
  return s;
}

std::string line_of(const YAML::Mark& mark) { return std::to_string(mark.is_null() ? 1 : mark.line + 1); }

// Flow text, stopping once past kShown characters; each level adds a bracket, so depth is bounded too.
void render(const YAML::Node& node, std::string& out) {
  if (out.size() > kShown) return;
  if (node.IsScalar()) {
    out.append(node.Scalar(), 0, kShown + 1);
  } else if (node.IsSequence()) {
    out += '[';
    for (std::size_t i = 0; i < node.size() && out.size() <= kShown; ++i) {
      if (i) out += ", ";
      render(node[i], out);
    }
    out += ']';
  } else if (node.IsMap()) {
    out += '{';
    bool first = true;
    for (auto it = node.begin(); it != node.end() && out.size() <= kShown; ++it) {
      if (!first) out += ", ";
      first = false;
      render(it->first, out);
      out += ": ";
      render(it->second, out);
    }
    out += '}';
  } else {
    out += '~';
  }
}

// Every mapping of the parsed tree, each key once. yaml-cpp keeps both entries of a repeated key
// (lookups find the first), so the entries and their marks show it. An alias is the node of its
// anchor, with the anchor's mark: each collection is walked once, so aliases (even a
// self-referencing `&g [*g]`) cost nothing.
class DuplicateKeys {
 public:
  explicit DuplicateKeys(const std::string& source) : source_(source) {}

  void walk(const YAML::Node& node) {
    if (!node.IsMap() && !node.IsSequence()) return;
    const YAML::Mark mark = node.Mark();
    if (!mark.is_null() && !walked_.insert({mark.pos, mark.line, mark.column, node.IsMap()}).second) return;
    if (node.IsSequence()) {
      for (std::size_t i = 0; i < node.size(); ++i) {
        path_.push_back(index_text(i));
        walk(node[i]);
        path_.pop_back();
      }
      return;
    }
    std::map<std::string, YAML::Mark> seen;
    for (const auto& item : node) {
      if (item.first.IsScalar()) {  // other keys are rejected by the readers (require_map)
        const std::string& name = item.first.Scalar();
        const auto [it, first] = seen.emplace(name, item.first.Mark());
        if (!first) fail(name, it->second, item.first.Mark(), item.second);
        path_.push_back(name);
      } else {
        path_.push_back("?");
      }
      walk(item.second);
      path_.pop_back();
    }
  }

 private:
  [[noreturn]] void fail(const std::string& name, const YAML::Mark& first, const YAML::Mark& again, const YAML::Node& value) const {
    std::string key;
    for (const std::string& part : path_) key += (key.empty() || part[0] == '[' ? "" : ".") + part;
    key += (key.empty() ? "" : ".") + name;
    // Two keys of a flow mapping can share a line: then the columns tell them apart.
    const auto place = [&](const YAML::Mark& m) {
      return first.line == again.line ? line_of(m) + ":" + std::to_string(m.column + 1) : line_of(m);
    };
    throw Error(source_ + ":" + line_of(again) + ": " + key, ConfigReader::show(value),
                "key given twice in one mapping, on lines " + place(first) + " and " + place(again) +
                    " (a YAML reader keeps only one of them): write it once");
  }

  const std::string& source_;
  std::set<std::tuple<int, int, int, bool>> walked_;
  std::vector<std::string> path_;
};

// Applies one override to a mapping root; returns its key path.
std::string apply_override(YAML::Node& root, const std::string& source, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw Error(source + ": --set", assignment, "need key.path=value, e.g. mesh.elements=35000");
  const std::string key = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream in(key);
  for (std::string part; std::getline(in, part, '.');) {
    if (part.empty()) throw Error(source + ": --set", assignment, "need key.path=value with non-empty key parts");
    parts.push_back(part);
  }
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception&) {
    throw Error(source + ": --set " + key, value, "need a YAML scalar or flow value");
  }
  // yaml-cpp nodes are handles: walk by reassigning references into the tree.
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (next.IsDefined() && !next.IsMap())
      throw Error(source + ": --set " + key, value, "'" + parts[i] + "' is not a section that can hold '" + parts[i + 1] + "'");
    chain.push_back(next);
  }
  chain.back()[parts.back()] = parsed;
  return key;
}

}  // namespace

std::string detail::join(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s;
}

std::string detail::alternatives(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return s;
}

bool ConfigTree::is_user_model() const { return root.IsMap() && root["model"].IsDefined(); }

ConfigTree parse_config(const std::string& yaml_text, const std::string& source, const std::vector<std::string>& overrides) {
  ConfigTree config;
  config.source = source;
  try {
    config.root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {  // ParserException, DeepRecursion (nesting too deep), ...
    throw Error(source + ":" + line_of(e.mark) + ": YAML", "(unparsable)", "need valid YAML: " + e.msg);
  }
  const YAML::Node& root = config.root;
  // An empty file is more likely a truncated write or a wrong path than a request for defaults.
  if (root.IsNull())
    throw Error(source + ":1: (root)", "(empty)", "need a mapping of model keys (write {} for the built-in defaults)");
  if (!root.IsMap())
    throw Error(source + ":" + line_of(root.Mark()) + ": (root)", ConfigReader::show(root),
                "need a mapping of model keys (element, geometry, ...)");
  DuplicateKeys(source).walk(root);
  for (const auto& o : overrides) config.overridden.push_back(apply_override(config.root, source, o));
  return config;
}

ConfigTree load_config(const std::string& path, const std::vector<std::string>& overrides) {
  return parse_config(read_config_text(path), path, overrides);
}

std::string ConfigReader::origin(const YAML::Node& node, const std::string& key) const {
  for (const auto& o : config_.overridden)
    if (inside(key, o)) return config_.source + " (--set)";
  if (!node.IsDefined() || node.Mark().is_null()) return config_.source;
  return config_.source + ":" + line_of(node.Mark());
}

void ConfigReader::fail(const YAML::Node& node, const std::string& key, const std::string& value, const std::string& expected) const {
  throw Error(origin(node, key) + ": " + key, value, expected);
}

std::string ConfigReader::show(const YAML::Node& node) {
  if (!given(node)) return "(empty)";
  std::string out;
  render(node, out);
  if (out.size() > kShown) out.resize(kShown), out += "...";
  return out;
}

void ConfigReader::require_map(const YAML::Node& node, const std::string& key, const std::set<std::string>& allowed) const {
  const std::string names = detail::join(std::vector<std::string>(allowed.begin(), allowed.end()));
  if (!node.IsMap()) fail(node, key, show(node), "need a mapping with keys from {" + names + "}");
  record(node, key);
  for (const auto& item : node) {
    if (!item.first.IsScalar()) fail(item.first, key, show(item.first), "need plain keys from {" + names + "}");
    const std::string name = item.first.Scalar();
    const std::string full = key == "(root)" ? name : key + "." + name;
    if (!allowed.count(name)) fail(item.first, full, show(item.second), "unknown key; expected one of {" + names + "}");
  }
}

}  // namespace ssmkit::fem
