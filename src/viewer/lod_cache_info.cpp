// Reading back the layer info of an LOD cache: every key the server and the page use is
// checked for its type before anything is taken from it.
#include "lod_cache_info.hpp"

#include "cloudforge/core/json_depth.hpp"

namespace cloudforge::viewer {
namespace {

using nlohmann::json;

bool is_count(const json& j) {
  return j.is_number_unsigned();
}

bool is_point(const json& j) {
  if (!j.is_array() || j.size() != 3) return false;
  for (const json& v : j) {
    if (!v.is_number()) return false;
  }
  return true;
}

bool all_strings(const json& j) {
  if (!j.is_array()) return false;
  for (const json& v : j) {
    if (!v.is_string()) return false;
  }
  return true;
}

// One entry of "fields" as layout_of made it.
std::optional<ScalarField> read_field(const json& j) {
  if (!j.is_object() || !j.contains("name") || !j["name"].is_string() || !j.contains("min") ||
      !j["min"].is_number() || !j.contains("max") || !j["max"].is_number()) {
    return std::nullopt;
  }
  ScalarField field{j["name"].get<std::string>(), j["min"].get<double>(), j["max"].get<double>()};
  if (!j.contains("label")) return field;
  const json& labels = j.value("labels", json());
  if (j["label"] != true || !labels.is_array() || labels.size() > kMaxListedLabels ||
      !j.contains("label_count") || !is_count(j["label_count"]) ||
      j["label_count"].get<std::size_t>() > kMaxCountedLabels + 1) {
    return std::nullopt;
  }
  field.label = true;
  for (const json& v : labels) {
    if (!v.is_number_integer()) return std::nullopt;
    field.labels.push_back(v.get<std::int64_t>());
  }
  field.label_count = j["label_count"].get<std::size_t>();
  return field;
}

std::nullopt_t reject(std::string* why, const std::string& reason) {
  if (why) *why = "layer info: " + reason;
  return std::nullopt;
}

}  // namespace

std::optional<std::pair<json, PointLayout>> read_layer_info(std::string_view text,
                                                            std::size_t points, std::size_t nodes,
                                                            std::string* why) {
  // The info is a few levels deep; deeper nesting is refused before the recursive parser sees it.
  if (json_too_deep_at(text, 8)) return reject(why, "nested too deeply");
  json info = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!info.is_object()) return reject(why, "not a JSON object");
  for (const char* key : {"name", "kind", "format", "encoding"}) {
    if (!info.contains(key) || !info[key].is_string()) return reject(why, std::string(key));
  }
  if (info["kind"] != "cloud") return reject(why, "not a cloud");
  if (!info.contains("file_fields") || !all_strings(info["file_fields"])) {
    return reject(why, "file_fields");
  }
  for (const char* key : {"points_in_file", "points", "triangles"}) {
    if (!info.contains(key) || !is_count(info[key])) return reject(why, std::string(key));
  }
  if (info["points"] != points || info["points_in_file"].get<std::size_t>() < points ||
      info["triangles"] != 0) {
    return reject(why, "point counts do not match the nodes");
  }
  const json& lod = info.value("lod", json());
  if (!lod.is_object() || lod.value("nodes", json()) != nodes ||
      lod.value("points", json()) != points || !lod.value("from_cache", json()).is_boolean()) {
    return reject(why, "lod summary does not match the nodes");
  }
  const json& bbox = info.value("bbox", json());
  if (!bbox.is_object() || !is_point(bbox.value("min", json())) ||
      !is_point(bbox.value("max", json()))) {
    return reject(why, "bbox");
  }
  if (info.contains("organized")) {
    const json& o = info["organized"];
    if (!o.is_array() || o.size() != 2 || !is_count(o[0]) || !is_count(o[1])) {
      return reject(why, "organized");
    }
  }
  PointLayout layout;
  const json& colors = info.value("colors", json());
  const json& normals = info.value("normals", json());
  const json& fields = info.value("fields", json());
  if (!colors.is_boolean() || !normals.is_boolean() || !fields.is_array()) {
    return reject(why, "colors, normals or fields");
  }
  layout.colors = colors.get<bool>();
  layout.normals = normals.get<bool>();
  for (const json& f : fields) {
    auto field = read_field(f);
    if (!field) return reject(why, "a field without its name, range or labels");
    layout.fields.push_back(std::move(*field));
  }
  return std::pair{std::move(info), std::move(layout)};
}

}  // namespace cloudforge::viewer
