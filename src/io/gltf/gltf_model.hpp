#pragma once
// tinygltf behind checks (internal to io/gltf): loading with no file access outside the glTF's
// folder and no image decoding, and accessors read only after every range is validated.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <tiny_gltf.h>

namespace cloudforge::io::detail {

[[noreturn]] void gltf_fail(std::string_view file, const std::string& what);

// Parses GLB (by its "glTF" magic) or glTF JSON. `base_dir` is the folder external buffers and
// images may come from; empty: none. Throws IoError with tinygltf's message.
tinygltf::Model load_gltf_model(std::span<const std::byte> bytes, std::string_view file,
                                const std::string& base_dir);

// An accessor's elements, tightly packed in their component type, sparse values applied.
struct AccessorData {
  int component_type = TINYGLTF_COMPONENT_TYPE_FLOAT;
  int components = 1;  // per element: 1 (SCALAR) to 4 (VEC4)
  bool normalized = false;
  std::size_t count = 0;
  std::vector<std::byte> packed;  // count * components * component size

  std::size_t component_size() const;
  // Element i's component c as stored (integers exact in double).
  double raw(std::size_t i, int c) const;
  // As raw(), normalized integers mapped to [0, 1] or [-1, 1].
  double value(std::size_t i, int c) const;
};

// Reads accessors of `model` within a budget of elements (an instancing bomb stops early).
class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& model, std::string_view file, std::size_t budget)
      : model_(model), file_(file), budget_(budget) {}
  // Checks the accessor (index, component type, type a SCALAR or VECn with n among
  // `components`, every byte range) and copies its elements; `what` names it in errors.
  AccessorData read(int index, std::span<const int> components, const std::string& what);
  // The bytes of a buffer view, range-checked.
  std::span<const std::byte> view_bytes(int view, const std::string& what) const;
  // Charges `elements` against the budget (vertices made by transforms count too).
  void charge(std::size_t elements, const std::string& what);

 private:
  const tinygltf::Model& model_;
  std::string_view file_;
  std::size_t budget_;
};

}  // namespace cloudforge::io::detail
