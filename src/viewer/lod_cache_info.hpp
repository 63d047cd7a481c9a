#pragma once
// The layer info kept in an LOD cache, read back as untrusted JSON.
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

#include "cloudforge/viewer/geometry_encoding.hpp"

namespace cloudforge::viewer {

// The info and the point layout it describes, or nullopt with the reason in *why when it is
// not JSON, lacks a key the viewer reads, has one of the wrong type, or counts other than
// `points` points in `nodes` nodes.
std::optional<std::pair<nlohmann::json, PointLayout>> read_layer_info(std::string_view text,
                                                                      std::size_t points,
                                                                      std::size_t nodes,
                                                                      std::string* why);

}  // namespace cloudforge::viewer
