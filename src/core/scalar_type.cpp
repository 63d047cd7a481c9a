#include "cloudforge/core/scalar_type.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace cloudforge {
namespace {

template <typename T>
double load(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return static_cast<double>(v);
}

template <typename T>
void store(double value, std::byte* p) {
  T v;
  if constexpr (std::is_floating_point_v<T>) {
    v = static_cast<T>(value);
  } else {
    // Saturate so an out-of-range value never becomes undefined behaviour.
    if (std::isnan(value)) {
      v = 0;
    } else if (value <= static_cast<double>(std::numeric_limits<T>::lowest())) {
      v = std::numeric_limits<T>::lowest();
    } else if (value >= static_cast<double>(std::numeric_limits<T>::max())) {
      v = std::numeric_limits<T>::max();
    } else {
      v = static_cast<T>(std::llround(value));
    }
  }
  std::memcpy(p, &v, sizeof(T));
}

}  // namespace

std::size_t scalar_size(ScalarType type) {
  switch (type) {
    case ScalarType::Int8:
    case ScalarType::UInt8:
      return 1;
    case ScalarType::Int16:
    case ScalarType::UInt16:
      return 2;
    case ScalarType::Int32:
    case ScalarType::UInt32:
    case ScalarType::Float32:
      return 4;
    case ScalarType::Int64:
    case ScalarType::UInt64:
    case ScalarType::Float64:
      return 8;
  }
  return 0;
}

std::string_view scalar_name(ScalarType type) {
  switch (type) {
    case ScalarType::Int8:
      return "int8";
    case ScalarType::UInt8:
      return "uint8";
    case ScalarType::Int16:
      return "int16";
    case ScalarType::UInt16:
      return "uint16";
    case ScalarType::Int32:
      return "int32";
    case ScalarType::UInt32:
      return "uint32";
    case ScalarType::Int64:
      return "int64";
    case ScalarType::UInt64:
      return "uint64";
    case ScalarType::Float32:
      return "float32";
    case ScalarType::Float64:
      return "float64";
  }
  return "?";
}

bool is_floating(ScalarType type) {
  return type == ScalarType::Float32 || type == ScalarType::Float64;
}

bool is_signed(ScalarType type) {
  switch (type) {
    case ScalarType::UInt8:
    case ScalarType::UInt16:
    case ScalarType::UInt32:
    case ScalarType::UInt64:
      return false;
    default:
      return true;
  }
}

std::optional<ScalarType> scalar_from_pcd(char letter, std::size_t size) {
  switch (letter) {
    case 'I':
      if (size == 1) return ScalarType::Int8;
      if (size == 2) return ScalarType::Int16;
      if (size == 4) return ScalarType::Int32;
      if (size == 8) return ScalarType::Int64;
      break;
    case 'U':
      if (size == 1) return ScalarType::UInt8;
      if (size == 2) return ScalarType::UInt16;
      if (size == 4) return ScalarType::UInt32;
      if (size == 8) return ScalarType::UInt64;
      break;
    case 'F':
      if (size == 4) return ScalarType::Float32;
      if (size == 8) return ScalarType::Float64;
      break;
    default:
      break;
  }
  return std::nullopt;
}

char pcd_letter(ScalarType type) {
  if (is_floating(type)) return 'F';
  return is_signed(type) ? 'I' : 'U';
}

double load_as_double(ScalarType type, const std::byte* p) {
  switch (type) {
    case ScalarType::Int8:
      return load<std::int8_t>(p);
    case ScalarType::UInt8:
      return load<std::uint8_t>(p);
    case ScalarType::Int16:
      return load<std::int16_t>(p);
    case ScalarType::UInt16:
      return load<std::uint16_t>(p);
    case ScalarType::Int32:
      return load<std::int32_t>(p);
    case ScalarType::UInt32:
      return load<std::uint32_t>(p);
    case ScalarType::Int64:
      return load<std::int64_t>(p);
    case ScalarType::UInt64:
      return load<std::uint64_t>(p);
    case ScalarType::Float32:
      return load<float>(p);
    case ScalarType::Float64:
      return load<double>(p);
  }
  return 0.0;
}

void store_from_double(ScalarType type, double value, std::byte* p) {
  switch (type) {
    case ScalarType::Int8:
      return store<std::int8_t>(value, p);
    case ScalarType::UInt8:
      return store<std::uint8_t>(value, p);
    case ScalarType::Int16:
      return store<std::int16_t>(value, p);
    case ScalarType::UInt16:
      return store<std::uint16_t>(value, p);
    case ScalarType::Int32:
      return store<std::int32_t>(value, p);
    case ScalarType::UInt32:
      return store<std::uint32_t>(value, p);
    case ScalarType::Int64:
      return store<std::int64_t>(value, p);
    case ScalarType::UInt64:
      return store<std::uint64_t>(value, p);
    case ScalarType::Float32:
      return store<float>(value, p);
    case ScalarType::Float64:
      return store<double>(value, p);
  }
}

}  // namespace cloudforge
