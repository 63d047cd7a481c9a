#pragma once
// One value <-> name table per enum (VoxelMode, NormalOrientation, ...), declared beside the enum
// in its module's header, so the pipeline, the CLI and messages share the names. An unknown name
// is reported by the caller, never mapped to a default.
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace cloudforge {

template <class T>
struct NamedValue {
  T value;
  std::string_view name;
};

// The name of `value` in `table`, or empty when the table lacks it.
template <class T>
std::string_view name_of(std::span<const NamedValue<T>> table, const T& value) {
  for (const auto& e : table) {
    if (e.value == value) return e.name;
  }
  return {};
}

// The value `name` names in `table`, or nullopt.
template <class T>
std::optional<T> value_named(std::span<const NamedValue<T>> table, std::string_view name) {
  for (const auto& e : table) {
    if (e.name == name) return e.value;
  }
  return std::nullopt;
}

// Every name in `table`, in order.
template <class T>
std::vector<std::string> names_of(std::span<const NamedValue<T>> table) {
  std::vector<std::string> out;
  for (const auto& e : table) out.emplace_back(e.name);
  return out;
}

}  // namespace cloudforge
