#pragma once
// Hand-built glTF files for the tests: a JSON document and a binary buffer, written as .gltf
// (base64 data URI) or .glb, so each test can break exactly one thing.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cloudforge::test {

inline std::string base64(const std::vector<std::uint8_t>& bytes) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t b0 = bytes[i], b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0,
                        b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kDigits[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kDigits[v & 63] : '=';
  }
  return out;
}

struct GltfBuilder {
  nlohmann::json doc = {{"asset", {{"version", "2.0"}}}};
  std::vector<std::uint8_t> bin;

  template <typename T>
  int view(const std::vector<T>& values) {
    while (bin.size() % 4 != 0) bin.push_back(0);
    const std::size_t offset = bin.size();
    bin.resize(offset + values.size() * sizeof(T));
    std::memcpy(bin.data() + offset, values.data(), values.size() * sizeof(T));
    doc["bufferViews"].push_back(
        {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(T)}});
    return static_cast<int>(doc["bufferViews"].size() - 1);
  }
  template <typename T>
  int accessor(const std::vector<T>& values, int component_type, const char* type,
               std::size_t count) {
    doc["accessors"].push_back({{"bufferView", view(values)},
                                {"componentType", component_type},
                                {"type", type},
                                {"count", count}});
    return static_cast<int>(doc["accessors"].size() - 1);
  }
  // One mesh with one primitive over `positions` (x y z ...), optional uint16 indices, in a
  // scene of one node with no transform.
  void triangle_mesh(const std::vector<float>& positions, const std::vector<std::uint16_t>& indices,
                     int mode = 4) {
    nlohmann::json prim = {
        {"attributes", {{"POSITION", accessor(positions, 5126, "VEC3", positions.size() / 3)}}},
        {"mode", mode}};
    if (!indices.empty()) prim["indices"] = accessor(indices, 5123, "SCALAR", indices.size());
    doc["meshes"].push_back({{"primitives", {prim}}});
    doc["nodes"].push_back({{"mesh", 0}});
    doc["scenes"] = {{{"nodes", {0}}}};
    doc["scene"] = 0;
  }
  nlohmann::json& primitive() { return doc["meshes"][0]["primitives"][0]; }

  std::string gltf() const {
    nlohmann::json j = doc;
    j["buffers"] = {{{"byteLength", bin.size()},
                     {"uri", "data:application/octet-stream;base64," + base64(bin)}}};
    return j.dump();
  }
  std::string glb() const {
    nlohmann::json j = doc;
    j["buffers"] = {{{"byteLength", bin.size()}}};
    std::string json = j.dump();
    while (json.size() % 4 != 0) json += ' ';
    std::vector<std::uint8_t> data = bin;
    while (data.size() % 4 != 0) data.push_back(0);
    std::string out;
    auto u32 = [&out](std::uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    out += "glTF";
    u32(2);
    u32(static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + data.size()));
    u32(static_cast<std::uint32_t>(json.size()));
    out += "JSON";
    out += json;
    u32(static_cast<std::uint32_t>(data.size()));
    out.append("BIN\0", 4);
    out.append(reinterpret_cast<const char*>(data.data()), data.size());
    return out;
  }
};

}  // namespace cloudforge::test
