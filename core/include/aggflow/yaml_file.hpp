#pragma once
// The one way aggflow reads a YAML file (run configs, sweep and compare files, overlays): parse
// errors and unreadable files become ConfigError at FILE:LINE:COLUMN, and every node can say where
// it was written.

#include "aggflow/params.hpp"

#include <yaml-cpp/yaml.h>

#include <string>

namespace aggflow {

/// Parse `file`. `what` names the kind of file in messages ("config file", "sweep file"); `text`,
/// if given, receives the file as read. Throws ConfigError: FILE:1:1 if it does not exist or cannot
/// be read, FILE:LINE:COLUMN for a YAML syntax error.
YAML::Node load_yaml_file(const std::string& file, const std::string& what = "config file", std::string* text = nullptr);
/// The same for YAML text; `name` stands for the file in messages.
YAML::Node load_yaml_string(const std::string& text, const std::string& name);
/// Where node `n` of `file` starts (1-based; line 0 when the node has no position, e.g. it was
/// built in memory).
SourceMark mark_of(const std::string& file, const YAML::Node& n);

}  // namespace aggflow
