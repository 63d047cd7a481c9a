#pragma once
// A checker for the subset of JSON Schema (draft 2020-12) that web/schema/run_events.schema.json
// uses, so the tests need no schema library: type (a name or a list), enum, const, required,
// properties, additionalProperties (true/false), items (one schema), minItems, maxItems, minimum,
// maximum, oneOf, anyOf and $ref to a JSON pointer inside the same document ("#/$defs/...").
// $schema, $id, title, description, $comment and $defs are annotations. Any other keyword is
// reported as an error rather than ignored, so the schema cannot promise more than is checked.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cloudforge::test {

// Every way `value` breaks `schema`, each as "PATH: what" (PATH a JSON pointer into `value`,
// "" for the value itself); empty when it conforms.
std::vector<std::string> schema_errors(const nlohmann::json& schema, const nlohmann::json& value);

// Reads and parses a JSON file (throws std::runtime_error when it cannot).
nlohmann::json read_json_file(const std::string& path);

}  // namespace cloudforge::test
