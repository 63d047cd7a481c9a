#pragma once
// A guard for JSON readers whose walks recurse (nlohmann's, tinygltf's): the nesting is measured
// on the text before anything is parsed.
#include <cstddef>
#include <optional>
#include <string_view>

namespace cloudforge {

// The byte offset of the first '[' or '{' nested deeper than `max_depth`, if any (brackets in
// strings are skipped; the text need not be valid JSON). One pass.
std::optional<std::size_t> json_too_deep_at(std::string_view text, std::size_t max_depth);

}  // namespace cloudforge
