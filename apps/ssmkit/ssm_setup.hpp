// What `ssmkit ssm` and `ssmkit control` share before their own work: names of outputs and
// actuators resolved against a config's keys.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace ssmkit::cli {

/// One line of progress.
using Progress = std::function<void(const std::string&)>;

/// The index of `name` in `names`, or an ssmkit::Error naming `key` and listing the names.
int index_of_name(const std::vector<std::string>& names, const std::string& name, const std::string& key, const std::string& what);

}  // namespace ssmkit::cli
