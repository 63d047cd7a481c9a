#include "support/json_schema.hpp"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace cloudforge::test {
namespace {

using nlohmann::json;

const std::set<std::string> kAnnotations = {"$schema",     "$id",      "title",
                                            "description", "$comment", "$defs"};

bool has_type(const json& v, const std::string& type) {
  if (type == "object") return v.is_object();
  if (type == "array") return v.is_array();
  if (type == "string") return v.is_string();
  if (type == "boolean") return v.is_boolean();
  if (type == "null") return v.is_null();
  if (type == "number") return v.is_number();
  // A float with no fraction counts as an integer, as JSON Schema says.
  if (type == "integer") {
    return v.is_number_integer() ||
           (v.is_number_float() && v.get<double>() == static_cast<double>(v.get<std::int64_t>()));
  }
  throw std::invalid_argument("unknown JSON Schema type '" + type + "'");
}

std::string shown(const json& v) {
  std::string s = v.dump();
  return s.size() > 80 ? s.substr(0, 77) + "..." : s;
}

class Checker {
 public:
  explicit Checker(const json& root) : root_(root) {}

  void check(const json& schema, const json& v, const std::string& path,
             std::vector<std::string>& errors, int depth = 0) const {
    auto fail = [&](const std::string& what) { errors.push_back(path + ": " + what); };
    if (depth > 64) return fail("schema $ref nesting deeper than 64");
    if (schema.is_boolean()) {
      if (!schema.get<bool>()) fail("is not allowed here (not in the schema's properties)");
      return;
    }
    if (!schema.is_object()) return fail("schema is not an object: " + shown(schema));
    for (const auto& [key, rule] : schema.items()) {
      if (kAnnotations.count(key)) continue;
      if (key == "$ref") {
        check(resolve(rule.get<std::string>()), v, path, errors, depth + 1);
      } else if (key == "type") {
        bool ok = false;
        for (const json& t : rule.is_array() ? rule : json::array({rule})) {
          ok = ok || has_type(v, t.get<std::string>());
        }
        if (!ok) fail("is " + shown(v) + ", not of type " + rule.dump());
      } else if (key == "enum") {
        if (std::find(rule.begin(), rule.end(), v) == rule.end()) {
          fail(shown(v) + " is not one of " + rule.dump());
        }
      } else if (key == "const") {
        if (v != rule) fail("is " + shown(v) + ", not " + rule.dump());
      } else if (key == "required") {
        if (!v.is_object()) continue;
        for (const json& name : rule) {
          if (!v.contains(name.get<std::string>())) fail("lacks the field " + name.dump());
        }
      } else if (key == "properties") {
        if (!v.is_object()) continue;
        for (const auto& [name, sub] : rule.items()) {
          if (v.contains(name)) check(sub, v[name], path + "/" + name, errors, depth + 1);
        }
      } else if (key == "additionalProperties") {
        if (!v.is_object()) continue;
        const json known = schema.value("properties", json::object());
        for (const auto& [name, sub] : v.items()) {
          if (!known.contains(name)) check(rule, sub, path + "/" + name, errors, depth + 1);
        }
      } else if (key == "items") {
        if (!v.is_array()) continue;
        for (std::size_t i = 0; i < v.size(); ++i) {
          check(rule, v[i], path + "/" + std::to_string(i), errors, depth + 1);
        }
      } else if (key == "minItems" || key == "maxItems") {
        if (!v.is_array()) continue;
        const auto n = rule.get<std::size_t>();
        if (key == "minItems" ? v.size() < n : v.size() > n) {
          fail("has " + std::to_string(v.size()) + " items (" + key + " " + rule.dump() + ")");
        }
      } else if (key == "minimum" || key == "maximum") {
        if (!v.is_number()) continue;
        const double x = v.get<double>(), bound = rule.get<double>();
        if (key == "minimum" ? x < bound : x > bound)
          fail(shown(v) + " is beyond " + key + " " + rule.dump());
      } else if (key == "oneOf" || key == "anyOf") {
        // The errors of the closest branch (fewest errors) explain a value no branch takes.
        std::size_t matched = 0;
        std::vector<std::string> closest;
        bool first = true;
        for (const json& branch : rule) {
          std::vector<std::string> e;
          check(branch, v, path, e, depth + 1);
          if (e.empty()) ++matched;
          if (first || e.size() < closest.size()) closest = std::move(e);
          first = false;
        }
        if (matched == 0) {
          fail("matches none of " + key + "; closest branch:");
          errors.insert(errors.end(), closest.begin(), closest.end());
        } else if (key == "oneOf" && matched > 1) {
          fail("matches " + std::to_string(matched) + " branches of oneOf");
        }
      } else {
        fail("unsupported JSON Schema keyword '" + key + "'");
      }
    }
  }

 private:
  const json& root_;

  const json& resolve(const std::string& ref) const {
    if (ref.rfind("#", 0) != 0) throw std::invalid_argument("only local $ref supported: " + ref);
    return root_.at(json::json_pointer(ref.substr(1)));
  }
};

}  // namespace

std::vector<std::string> schema_errors(const json& schema, const json& value) {
  std::vector<std::string> errors;
  Checker(schema).check(schema, value, "", errors);
  return errors;
}

json read_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  return json::parse(s.str());
}

}  // namespace cloudforge::test
