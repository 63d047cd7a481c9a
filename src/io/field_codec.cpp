#include "io/field_codec.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>

#include "io/text_scan.hpp"

namespace cloudforge::io::detail {
namespace {

template <typename T>
bool parse_signed(std::string_view token, std::byte* out) {
  std::int64_t v = 0;
  if (!parse_number(token, v)) return false;
  if (v < std::numeric_limits<T>::min() || v > std::numeric_limits<T>::max()) return false;
  const T t = static_cast<T>(v);
  std::memcpy(out, &t, sizeof(T));
  return true;
}

template <typename T>
bool parse_unsigned(std::string_view token, std::byte* out) {
  std::uint64_t v = 0;
  if (!parse_number(token, v)) return false;
  if (v > std::numeric_limits<T>::max()) return false;
  const T t = static_cast<T>(v);
  std::memcpy(out, &t, sizeof(T));
  return true;
}

template <typename T>
bool parse_floating(std::string_view token, std::byte* out) {
  T v{};
  if (!parse_number(token, v)) return false;
  std::memcpy(out, &v, sizeof(T));
  return true;
}

template <typename T, typename Wide>
void append_as(std::string& out, const std::byte* in) {
  T v;
  std::memcpy(&v, in, sizeof(T));
  append_number(out, static_cast<Wide>(v));
}

}  // namespace

bool parse_scalar(std::string_view token, ScalarType type, std::byte* out) {
  switch (type) {
    case ScalarType::Int8:
      return parse_signed<std::int8_t>(token, out);
    case ScalarType::Int16:
      return parse_signed<std::int16_t>(token, out);
    case ScalarType::Int32:
      return parse_signed<std::int32_t>(token, out);
    case ScalarType::Int64:
      return parse_signed<std::int64_t>(token, out);
    case ScalarType::UInt8:
      return parse_unsigned<std::uint8_t>(token, out);
    case ScalarType::UInt16:
      return parse_unsigned<std::uint16_t>(token, out);
    case ScalarType::UInt32:
      return parse_unsigned<std::uint32_t>(token, out);
    case ScalarType::UInt64:
      return parse_unsigned<std::uint64_t>(token, out);
    case ScalarType::Float32:
      return parse_floating<float>(token, out);
    case ScalarType::Float64:
      return parse_floating<double>(token, out);
  }
  return false;
}

void append_scalar(std::string& out, ScalarType type, const std::byte* in) {
  switch (type) {
    case ScalarType::Int8:
      return append_as<std::int8_t, std::int64_t>(out, in);
    case ScalarType::Int16:
      return append_as<std::int16_t, std::int64_t>(out, in);
    case ScalarType::Int32:
      return append_as<std::int32_t, std::int64_t>(out, in);
    case ScalarType::Int64:
      return append_as<std::int64_t, std::int64_t>(out, in);
    case ScalarType::UInt8:
      return append_as<std::uint8_t, std::uint64_t>(out, in);
    case ScalarType::UInt16:
      return append_as<std::uint16_t, std::uint64_t>(out, in);
    case ScalarType::UInt32:
      return append_as<std::uint32_t, std::uint64_t>(out, in);
    case ScalarType::UInt64:
      return append_as<std::uint64_t, std::uint64_t>(out, in);
    case ScalarType::Float32:
      return append_as<float, float>(out, in);
    case ScalarType::Float64:
      return append_as<double, double>(out, in);
  }
}

void byte_swap(std::byte* data, std::size_t size, std::size_t count) {
  if (size <= 1) return;
  for (std::size_t i = 0; i < count; ++i) std::reverse(data + i * size, data + (i + 1) * size);
}

}  // namespace cloudforge::io::detail
