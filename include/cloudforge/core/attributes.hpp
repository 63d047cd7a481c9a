#pragma once
// Named, typed per-point attributes (a PCD `curvature`, a PLY `quality`, a LAS
// `classification`): one contiguous array each, kept through I/O and pipelines.
#include <cstddef>
#include <cstring>
#include <deque>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cloudforge/core/scalar_type.hpp"

namespace cloudforge {

// One attribute: `count` values of `type` per element, element-major.
struct Attribute {
  ScalarType type = ScalarType::Float32;
  std::size_t count = 1;         // values per element (PCD COUNT)
  std::vector<std::byte> bytes;  // element_count() * count * scalar_size(type) bytes

  std::size_t value_size() const { return scalar_size(type); }
  std::size_t element_stride() const { return count * value_size(); }
  std::size_t element_count() const { return bytes.size() / element_stride(); }
  // The c-th value of element i, converted to double.
  double get(std::size_t i, std::size_t c = 0) const {
    return load_as_double(type, bytes.data() + (i * count + c) * value_size());
  }
  void set(std::size_t i, std::size_t c, double value) {
    store_from_double(type, value, bytes.data() + (i * count + c) * value_size());
  }
  // Typed view; T must match `type` in size (checked by the caller).
  template <typename T>
  std::span<T> as() {
    return {reinterpret_cast<T*>(bytes.data()), bytes.size() / sizeof(T)};
  }
  template <typename T>
  std::span<const T> as() const {
    return {reinterpret_cast<const T*>(bytes.data()), bytes.size() / sizeof(T)};
  }
  bool operator==(const Attribute&) const = default;
};

// Attributes in insertion order (file order is kept on write), looked up by name.
class AttributeMap {
 public:
  struct Entry {
    std::string name;
    Attribute attribute;
    bool operator==(const Entry&) const = default;
  };

  // Adds (or replaces) an attribute of `elements` zeroed elements and returns it. References stay
  // valid across later add() calls (not across remove()).
  Attribute& add(std::string_view name, ScalarType type, std::size_t count, std::size_t elements);
  Attribute* find(std::string_view name);
  const Attribute* find(std::string_view name) const;
  bool contains(std::string_view name) const { return find(name) != nullptr; }
  bool remove(std::string_view name);
  void clear() { entries_.clear(); }
  bool empty() const { return entries_.empty(); }
  std::size_t size() const { return entries_.size(); }

  // Keeps only the elements listed in `indices` (in that order) in every attribute.
  void select(std::span<const std::size_t> indices);
  // Resizes every attribute to `elements` elements (new ones zeroed).
  void resize(std::size_t elements);

  auto begin() { return entries_.begin(); }
  auto end() { return entries_.end(); }
  auto begin() const { return entries_.begin(); }
  auto end() const { return entries_.end(); }
  bool operator==(const AttributeMap&) const = default;

 private:
  std::deque<Entry> entries_;  // a deque keeps references stable as attributes are added
};

}  // namespace cloudforge
