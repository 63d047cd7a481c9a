#pragma once
// Stage parameters declared once, each bound to a field of the options struct the library call
// takes (PDAL's `args.add(name, help, storage, default)`): one line gives the name, unit, help and
// storage; the default is the options struct's own; choices come from the enum's name table;
// ranges are added on the returned spec (`.above(0)`). `fill()` turns validated JSON values into
// the options struct, so a stage's run function is the library call on it.
//
//   StageParams<VoxelGridOptions> p;
//   p.add("voxel_size", &VoxelGridOptions::voxel_size, "m", "Edge of a cubic voxel").above(0);
//   p.add("mode", &VoxelGridOptions::mode, kVoxelModeNames, "centroid: ...; nearest: ...");
//
// Parameters a stage needs beyond the library's struct (a viewpoint switch, a view index) live in
// a small stage options struct deriving from it, so they too are fields with defaults.
#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/named_values.hpp"
#include "cloudforge/pipeline/param_spec.hpp"

namespace cloudforge::pipeline {

// How one C++ field type is declared, written to JSON and read back (validated JSON only).
template <class T, class Enable = void>
struct ParamCodec;

template <>
struct ParamCodec<bool> {
  static constexpr ParamType type = ParamType::Bool;
  static nlohmann::json to_json(bool v) { return v; }
  static bool from_json(const nlohmann::json& v) { return v.get<bool>(); }
};

template <>
struct ParamCodec<double> {
  static constexpr ParamType type = ParamType::Number;
  static nlohmann::json to_json(double v) { return double_json(v); }
  static double from_json(const nlohmann::json& v) { return v.get<double>(); }
};

template <>
struct ParamCodec<float> {
  static constexpr ParamType type = ParamType::Number;
  static nlohmann::json to_json(float v) { return float_json(v); }
  static float from_json(const nlohmann::json& v) { return static_cast<float>(v.get<double>()); }
};

// Counts, sizes and seeds; unsigned ones get the range >= 0 unless a tighter one is given.
template <class T>
struct ParamCodec<T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>>> {
  static constexpr ParamType type = ParamType::Integer;
  static nlohmann::json to_json(T v) {
    if constexpr (std::is_unsigned_v<T>) {
      return static_cast<std::uint64_t>(v);
    } else {
      return static_cast<long long>(v);
    }
  }
  static T from_json(const nlohmann::json& v) { return static_cast<T>(integer_of(v)); }
};

// An index that may be unset: -1 in JSON.
template <>
struct ParamCodec<std::optional<std::size_t>> {
  static constexpr ParamType type = ParamType::Integer;
  static nlohmann::json to_json(const std::optional<std::size_t>& v) {
    return v ? nlohmann::json(static_cast<std::uint64_t>(*v)) : nlohmann::json(-1);
  }
  static std::optional<std::size_t> from_json(const nlohmann::json& v) {
    if (v.is_number_unsigned()) return static_cast<std::size_t>(v.get<std::uint64_t>());
    if (integer_of(v) < 0) return std::nullopt;
    return static_cast<std::size_t>(integer_of(v));
  }
};

template <>
struct ParamCodec<std::string> {
  static constexpr ParamType type = ParamType::String;
  static nlohmann::json to_json(const std::string& v) { return v; }
  static std::string from_json(const nlohmann::json& v) { return v.get<std::string>(); }
};

template <>
struct ParamCodec<Eigen::Vector3f> {
  static constexpr ParamType type = ParamType::Vector3;
  static nlohmann::json to_json(const Eigen::Vector3f& v) {
    return nlohmann::json::array({float_json(v.x()), float_json(v.y()), float_json(v.z())});
  }
  static Eigen::Vector3f from_json(const nlohmann::json& v) {
    return {static_cast<float>(v[0].get<double>()), static_cast<float>(v[1].get<double>()),
            static_cast<float>(v[2].get<double>())};
  }
};

// A rigid pose: a row-major 4x4 that ParamSpec::check proved rigid.
template <class Scalar>
struct ParamCodec<Eigen::Transform<Scalar, 3, Eigen::Isometry>> {
  using Pose = Eigen::Transform<Scalar, 3, Eigen::Isometry>;
  static constexpr ParamType type = ParamType::Matrix4;
  static nlohmann::json to_json(const Pose& v) {
    return matrix4_json(v.matrix().template cast<double>());
  }
  static Pose from_json(const nlohmann::json& v) {
    Pose t;
    t.matrix() = matrix4_of(v).template cast<Scalar>();
    return t;
  }
};

// A polygon or path: [[x, y, z], ...] (or flat); required (no sensible default).
template <>
struct ParamCodec<std::vector<Eigen::Vector3f>> {
  static constexpr ParamType type = ParamType::Points3;
  static nlohmann::json to_json(const std::vector<Eigen::Vector3f>& v);
  static std::vector<Eigen::Vector3f> from_json(const nlohmann::json& v);
};

template <class Options>
class StageParams {
 public:
  explicit StageParams(Options defaults = {}) : defaults_(std::move(defaults)) {}

  // A parameter bound to `field` (of Options or a base of it); its default is the field's value
  // in the defaults given to the constructor.
  template <class Field, class Owner>
  ParamSpec& add(std::string name, Field Owner::*field, std::string unit, std::string help) {
    static_assert(std::is_base_of_v<Owner, Options>, "the field must belong to the options");
    return bind<Field>(std::move(name), std::move(unit), std::move(help),
                       [field](Options& o) -> Field& { return o.*field; });
  }

  // A parameter bound through an accessor, for a nested field: [](Options& o) -> auto& {...}.
  template <class Access>
  ParamSpec& add_at(std::string name, Access access, std::string unit, std::string help) {
    using Field = std::remove_reference_t<decltype(access(std::declval<Options&>()))>;
    return bind<Field>(std::move(name), std::move(unit), std::move(help), std::move(access));
  }

  // A choice bound to `field`, its names from the value's table (in the table's order).
  template <class Field, class Owner>
  ParamSpec& add(std::string name, Field Owner::*field, std::span<const NamedValue<Field>> table,
                 std::string help) {
    static_assert(std::is_base_of_v<Owner, Options>, "the field must belong to the options");
    ParamSpec& spec = specs_.emplace_back();
    spec.name = name;
    spec.type = ParamType::Choice;
    spec.description = std::move(help);
    spec.choices = names_of(table);
    const std::string_view def = name_of(table, defaults_.*field);
    if (def.empty()) throw InvalidArgument(name, "the default has no name in its table");
    spec.default_value = std::string(def);
    bindings_.push_back({std::move(name),
                         [field, table](const nlohmann::json& v, Options& o) {
                           o.*field = *value_named(table, v.get<std::string>());
                         },
                         [field, table](const Options& o) {
                           return nlohmann::json(std::string(name_of(table, o.*field)));
                         }});
    return spec;
  }
  template <class Field, class Owner, std::size_t N>
  ParamSpec& add(std::string name, Field Owner::*field, const NamedValue<Field> (&table)[N],
                 std::string help) {
    return add(std::move(name), field, std::span<const NamedValue<Field>>(table), std::move(help));
  }

  // A file path bound to a string field: required, never empty.
  template <class Owner>
  ParamSpec& add_path(std::string name, std::string Owner::*field, std::string help) {
    ParamSpec& spec = add(std::move(name), field, "", std::move(help));
    spec.type = ParamType::Path;
    spec.default_value = nullptr;
    spec.required = true;
    return spec;
  }

  const std::deque<ParamSpec>& specs() const { return specs_; }
  const Options& defaults() const { return defaults_; }

  // The defaults with every bound parameter present in `values` written over them.
  Options fill(const nlohmann::json& values) const {
    Options o = defaults_;
    for (const Binding& b : bindings_) {
      if (const auto it = values.find(b.name); it != values.end() && !it->is_null()) {
        b.write(*it, o);
      }
    }
    return o;
  }
  // Every bound field of `o` as the JSON a pipeline would give for it.
  nlohmann::json read_back(const Options& o) const {
    nlohmann::json out = nlohmann::json::object();
    for (const Binding& b : bindings_) out[b.name] = b.read(o);
    return out;
  }

 private:
  struct Binding {
    std::string name;
    std::function<void(const nlohmann::json&, Options&)> write;
    std::function<nlohmann::json(const Options&)> read;
  };

  template <class Field, class Access>
  ParamSpec& bind(std::string name, std::string unit, std::string help, Access access) {
    using Codec = ParamCodec<std::remove_cv_t<Field>>;
    ParamSpec& spec = specs_.emplace_back();
    spec.name = name;
    spec.type = Codec::type;
    spec.unit = std::move(unit);
    spec.description = std::move(help);
    Options probe = defaults_;
    if constexpr (Codec::type == ParamType::Points3) {
      spec.required = true;  // default null
    } else {
      spec.default_value = Codec::to_json(access(probe));
    }
    // Float storage: a value the JSON double holds but a float does not is refused.
    spec.single_precision = std::is_same_v<Field, float> ||
                            std::is_same_v<Field, Eigen::Vector3f> ||
                            std::is_same_v<Field, std::vector<Eigen::Vector3f>> ||
                            std::is_same_v<Field, Eigen::Isometry3f>;
    if constexpr (std::is_same_v<Field, std::optional<std::size_t>>) {
      spec.min = -1;
    } else if constexpr (std::is_integral_v<Field> && std::is_unsigned_v<Field> &&
                         !std::is_same_v<Field, bool>) {
      spec.min = 0;
    }
    bindings_.push_back(
        {std::move(name),
         [access](const nlohmann::json& v, Options& o) { access(o) = Codec::from_json(v); },
         [access](const Options& o) {
           Options copy = o;  // the accessor takes a mutable struct
           return Codec::to_json(access(copy));
         }});
    return spec;
  }

  Options defaults_;
  std::deque<ParamSpec> specs_;  // a deque: the spec returned by add() stays put
  std::vector<Binding> bindings_;
};

}  // namespace cloudforge::pipeline
