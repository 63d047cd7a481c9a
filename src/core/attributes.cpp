#include "cloudforge/core/attributes.hpp"

#include <algorithm>

namespace cloudforge {

Attribute& AttributeMap::add(std::string_view name, ScalarType type, std::size_t count,
                             std::size_t elements) {
  Attribute attribute;
  attribute.type = type;
  attribute.count = count == 0 ? 1 : count;
  attribute.bytes.assign(elements * attribute.element_stride(), std::byte{0});
  if (Attribute* existing = find(name)) {
    *existing = std::move(attribute);
    return *existing;
  }
  entries_.push_back({std::string(name), std::move(attribute)});
  return entries_.back().attribute;
}

Attribute* AttributeMap::find(std::string_view name) {
  auto it = std::find_if(entries_.begin(), entries_.end(),
                         [&](const Entry& e) { return e.name == name; });
  return it == entries_.end() ? nullptr : &it->attribute;
}

const Attribute* AttributeMap::find(std::string_view name) const {
  return const_cast<AttributeMap*>(this)->find(name);
}

bool AttributeMap::remove(std::string_view name) {
  auto it = std::find_if(entries_.begin(), entries_.end(),
                         [&](const Entry& e) { return e.name == name; });
  if (it == entries_.end()) return false;
  entries_.erase(it);
  return true;
}

void AttributeMap::select(std::span<const std::size_t> indices) {
  for (Entry& entry : entries_) {
    Attribute& a = entry.attribute;
    const std::size_t stride = a.element_stride();
    std::vector<std::byte> picked(indices.size() * stride);
    for (std::size_t k = 0; k < indices.size(); ++k) {
      std::memcpy(picked.data() + k * stride, a.bytes.data() + indices[k] * stride, stride);
    }
    a.bytes = std::move(picked);
  }
}

void AttributeMap::resize(std::size_t elements) {
  for (Entry& entry : entries_) {
    entry.attribute.bytes.resize(elements * entry.attribute.element_stride(), std::byte{0});
  }
}

}  // namespace cloudforge
