#include "ssm_setup.hpp"

#include <ssmkit/core/error.hpp>

#include <algorithm>

namespace ssmkit::cli {

int index_of_name(const std::vector<std::string>& names, const std::string& name, const std::string& key, const std::string& what) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw Error(key, name.empty() ? "(empty)" : name, "the name of " + what + " of the model: one of {" + list + "}");
  }
  return static_cast<int>(it - names.begin());
}

}  // namespace ssmkit::cli
