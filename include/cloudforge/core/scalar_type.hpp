#pragma once
// Scalar types of per-point attributes, shared by every file format.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace cloudforge {

enum class ScalarType : std::uint8_t {
  Int8,
  UInt8,
  Int16,
  UInt16,
  Int32,
  UInt32,
  Int64,
  UInt64,
  Float32,
  Float64
};

// Size in bytes of one value.
std::size_t scalar_size(ScalarType type);
// Short name: "int8", "uint8", ... "float32", "float64".
std::string_view scalar_name(ScalarType type);
bool is_floating(ScalarType type);
bool is_signed(ScalarType type);
// The type from a PCD TYPE letter (I, U, F) and SIZE; nullopt for an invalid combination.
std::optional<ScalarType> scalar_from_pcd(char type_letter, std::size_t size);
// The PCD TYPE letter for a type.
char pcd_letter(ScalarType type);

// Reads one value of `type` at `p` (native byte order, no alignment needed) as double.
double load_as_double(ScalarType type, const std::byte* p);
// Writes `value` converted to `type` at `p` (saturating for integers, NaN becomes 0).
void store_from_double(ScalarType type, double value, std::byte* p);

}  // namespace cloudforge
