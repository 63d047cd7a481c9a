#include "io/gltf/gltf_model.hpp"

#include <algorithm>
#include <climits>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/json_depth.hpp"

namespace cloudforge::io::detail {
namespace {

namespace fs = std::filesystem;

constexpr std::uintmax_t kExternalFileLimit = std::uintmax_t{1} << 30;  // one buffer or image

// tinygltf joins the folder and the URI (and also tries "." + URI): accept only a regular file
// inside `base` (canonical), reached without "..", so a URI cannot leave the glTF's folder.
bool inside_folder(const std::string& path, const std::string& base) {
  if (base.empty()) return false;
  const fs::path given(path);
  for (const fs::path& part : given) {
    if (part == "..") return false;
  }
  std::error_code ec;
  const fs::path real = fs::canonical(given, ec);
  if (ec) return false;
  const fs::path relative = real.lexically_relative(base);
  if (relative.empty() || *relative.begin() == "..") return false;
  return fs::is_regular_file(real, ec) && fs::file_size(real, ec) <= kExternalFileLimit;
}

bool file_exists(const std::string& path, void* base) {
  return inside_folder(path, *static_cast<const std::string*>(base));
}

// tinygltf's default expands the path with wordexp (shell syntax); a URI is taken literally.
std::string expand_path(const std::string& path, void*) {
  return path;
}

bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                     void* base) {
  if (!inside_folder(path, *static_cast<const std::string*>(base))) {
    if (err) *err += "outside the glTF file's folder or not a regular file";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return !in.bad();
}

bool refuse_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing through the glTF reader is not allowed";
  return false;
}

// Keeps an image's encoded bytes, undecoded. A buffer-view image is left for the caller, which
// checks the view's range first: tinygltf hands over a pointer into the buffer unchecked.
bool keep_encoded_image(tinygltf::Image* image, int, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void*) {
  if (image->bufferView < 0 && bytes != nullptr && size > 0) {
    image->image.assign(bytes, bytes + size);
    image->as_is = true;
  }
  return true;
}

std::size_t component_bytes(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;  // INT and DOUBLE are not glTF 2.0 component types
  }
}

int type_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    default:
      return 0;
  }
}

template <typename T>
double load(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return static_cast<double>(v);
}

// True when [offset, offset + count * stride - stride + size) lies within `available` bytes.
bool fits(std::size_t offset, std::size_t count, std::size_t stride, std::size_t size,
          std::size_t available) {
  if (count == 0) return offset <= available;
  if (offset > available || size > available - offset) return false;
  return (count - 1) <= (available - offset - size) / stride;
}

// glTF's own nesting is shallow; tinygltf converts `extras` recursively, so a deep one would
// overflow the stack.
constexpr std::size_t kMaxJsonDepth = 256;

// The JSON text of a .gltf file, or of a GLB's first chunk (clipped to the file).
std::string_view json_text(std::span<const std::byte> bytes, bool binary) {
  const auto* chars = reinterpret_cast<const char*>(bytes.data());
  if (!binary) return {chars, bytes.size()};
  if (bytes.size() < 20) return {};
  std::uint32_t length = 0;
  std::memcpy(&length, chars + 12, sizeof(length));  // GLB is little-endian, as x86 and ARM
  return {chars + 20, std::min<std::size_t>(length, bytes.size() - 20)};
}

}  // namespace

void gltf_fail(std::string_view file, const std::string& what) {
  throw IoError(std::string(file), what);
}

tinygltf::Model load_gltf_model(std::span<const std::byte> bytes, std::string_view file,
                                const std::string& base_dir) {
  if (bytes.size() > UINT_MAX) gltf_fail(file, "larger than 4 GiB, which tinygltf cannot read");
  std::string base = base_dir;  // outlives the loader: the fs callbacks' user data
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&keep_encoded_image, nullptr);
  loader.SetFsCallbacks({&file_exists, &expand_path, &read_whole_file, &refuse_write, &base});
  tinygltf::Model model;
  std::string err, warn;
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const auto size = static_cast<unsigned int>(bytes.size());
  const bool binary = bytes.size() >= 4 && std::memcmp(data, "glTF", 4) == 0;
  if (const auto at = json_too_deep_at(json_text(bytes, binary), kMaxJsonDepth)) {
    gltf_fail(file, "JSON byte " + std::to_string(*at + (binary ? 20 : 0)) +
                        ": nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  }
  const bool ok = binary
                      ? loader.LoadBinaryFromMemory(&model, &err, &warn, data, size, base)
                      : loader.LoadASCIIFromString(&model, &err, &warn,
                                                   reinterpret_cast<const char*>(data), size, base);
  if (!ok) {
    std::replace(err.begin(), err.end(), '\n', ' ');
    while (!err.empty() && err.back() == ' ') err.pop_back();
    gltf_fail(file, "not a valid glTF file: " + (err.empty() ? std::string("parse error") : err));
  }
  return model;
}

std::size_t AccessorData::component_size() const {
  return component_bytes(component_type);
}

double AccessorData::raw(std::size_t i, int c) const {
  const std::byte* p = packed.data() + (i * components + c) * component_size();
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return load<std::int8_t>(p);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return load<std::uint8_t>(p);
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return load<std::int16_t>(p);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return load<std::uint16_t>(p);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return load<std::uint32_t>(p);
    default:
      return load<float>(p);
  }
}

double AccessorData::value(std::size_t i, int c) const {
  const double v = raw(i, c);
  if (!normalized) return v;
  switch (component_type) {  // the glTF specification's decoding of normalized integers
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return std::max(v / 127.0, -1.0);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return v / 255.0;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return std::max(v / 32767.0, -1.0);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return v / 65535.0;
    default:
      return v;
  }
}

std::span<const std::byte> AccessorReader::view_bytes(int view, const std::string& what) const {
  if (view < 0 || static_cast<std::size_t>(view) >= model_.bufferViews.size()) {
    gltf_fail(file_, what + ": buffer view " + std::to_string(view) +
                         " does not exist (the file has " +
                         std::to_string(model_.bufferViews.size()) + ")");
  }
  const tinygltf::BufferView& v = model_.bufferViews[static_cast<std::size_t>(view)];
  if (v.buffer < 0 || static_cast<std::size_t>(v.buffer) >= model_.buffers.size()) {
    gltf_fail(file_, what + ": buffer view " + std::to_string(view) + " names buffer " +
                         std::to_string(v.buffer) + ", which does not exist");
  }
  const std::vector<unsigned char>& data = model_.buffers[static_cast<std::size_t>(v.buffer)].data;
  if (!fits(v.byteOffset, 1, 1, v.byteLength, data.size())) {
    gltf_fail(file_, what + ": buffer view " + std::to_string(view) + " (offset " +
                         std::to_string(v.byteOffset) + ", length " + std::to_string(v.byteLength) +
                         ") runs past the end of its buffer of " + std::to_string(data.size()) +
                         " bytes");
  }
  return std::as_bytes(std::span(data.data() + v.byteOffset, v.byteLength));
}

void AccessorReader::charge(std::size_t elements, const std::string& what) {
  if (elements > budget_) {
    gltf_fail(file_, what +
                         ": the file asks for more elements than it could hold (more than "
                         "4 per byte of the file, counting every instance)");
  }
  budget_ -= elements;
}

AccessorData AccessorReader::read(int index, std::span<const int> components,
                                  const std::string& what) {
  if (index < 0 || static_cast<std::size_t>(index) >= model_.accessors.size()) {
    gltf_fail(file_, what + ": accessor " + std::to_string(index) +
                         " does not exist (the file has " +
                         std::to_string(model_.accessors.size()) + ")");
  }
  const tinygltf::Accessor& a = model_.accessors[static_cast<std::size_t>(index)];
  const std::string name = what + ": accessor " + std::to_string(index);
  AccessorData d;
  d.component_type = a.componentType;
  d.components = type_components(a.type);
  d.normalized = a.normalized;
  d.count = a.count;
  const std::size_t size = component_bytes(a.componentType);
  if (size == 0) {
    gltf_fail(file_, name + " has component type " + std::to_string(a.componentType) +
                         ", not one of glTF's (5120, 5121, 5122, 5123, 5125, 5126)");
  }
  if (std::find(components.begin(), components.end(), d.components) == components.end()) {
    std::string allowed;
    for (int c : components) allowed += (allowed.empty() ? "" : " or ") + std::to_string(c);
    gltf_fail(file_, name + " has " +
                         (d.components == 0 ? "an unsupported type"
                                            : std::to_string(d.components) + " components") +
                         "; expected " + allowed);
  }
  charge(d.count, name);
  const std::size_t element = size * static_cast<std::size_t>(d.components);
  d.packed.resize(d.count * element);
  if (a.bufferView >= 0) {
    const std::span<const std::byte> view = view_bytes(a.bufferView, name);
    const std::size_t declared =
        model_.bufferViews[static_cast<std::size_t>(a.bufferView)].byteStride;
    const std::size_t stride = declared == 0 ? element : declared;
    if (stride < element) {
      gltf_fail(file_, name + ": byte stride " + std::to_string(stride) +
                           " is smaller than one element (" + std::to_string(element) + " bytes)");
    }
    if (!fits(a.byteOffset, d.count, stride, element, view.size())) {
      gltf_fail(file_, name + ": " + std::to_string(d.count) + " elements of " +
                           std::to_string(element) + " bytes (stride " + std::to_string(stride) +
                           ", offset " + std::to_string(a.byteOffset) +
                           ") do not fit in its buffer view of " + std::to_string(view.size()) +
                           " bytes");
    }
    for (std::size_t i = 0; i < d.count; ++i) {
      std::memcpy(d.packed.data() + i * element, view.data() + a.byteOffset + i * stride, element);
    }
  }
  if (!a.sparse.isSparse) return d;
  const auto sparse_count = static_cast<std::size_t>(std::max(a.sparse.count, 0));
  if (a.sparse.count < 1 || sparse_count > d.count) {
    gltf_fail(file_, name + ": sparse count " + std::to_string(a.sparse.count) + " is outside 1.." +
                         std::to_string(d.count));
  }
  const std::size_t index_size = component_bytes(a.sparse.indices.componentType);
  if (a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
      a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_SHORT ||
      a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT || index_size == 0) {
    gltf_fail(file_, name + ": sparse indices must be unsigned byte, short or int");
  }
  const auto indices = view_bytes(a.sparse.indices.bufferView, name + " sparse indices");
  const auto values = view_bytes(a.sparse.values.bufferView, name + " sparse values");
  const auto index_offset = static_cast<std::size_t>(std::max(a.sparse.indices.byteOffset, 0));
  const auto value_offset = static_cast<std::size_t>(std::max(a.sparse.values.byteOffset, 0));
  if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0 ||
      !fits(index_offset, sparse_count, index_size, index_size, indices.size()) ||
      !fits(value_offset, sparse_count, element, element, values.size())) {
    gltf_fail(file_, name + ": sparse indices or values do not fit in their buffer views");
  }
  AccessorData index_data{a.sparse.indices.componentType, 1, false, sparse_count, {}};
  index_data.packed.assign(
      indices.begin() + static_cast<std::ptrdiff_t>(index_offset),
      indices.begin() + static_cast<std::ptrdiff_t>(index_offset + sparse_count * index_size));
  for (std::size_t k = 0; k < sparse_count; ++k) {
    const double target = index_data.raw(k, 0);
    if (target >= static_cast<double>(d.count)) {
      gltf_fail(file_, name + ": sparse index " +
                           std::to_string(static_cast<std::uint64_t>(target)) +
                           " is not below the accessor's count " + std::to_string(d.count));
    }
    std::memcpy(d.packed.data() + static_cast<std::size_t>(target) * element,
                values.data() + value_offset + k * element, element);
  }
  return d;
}

}  // namespace cloudforge::io::detail
