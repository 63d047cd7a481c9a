#pragma once
// Private to pipeline/: the JSON front end (bounded nesting, errors with file and position) and
// short renderings of user values for messages.
#include <cstddef>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace cloudforge::pipeline::detail {

// Deepest nesting of arrays and objects accepted; pipelines need about 5 levels. Bounding it keeps
// every recursive walk over a value (substitution, checks, dump) far from the stack's limit.
inline constexpr std::size_t kMaxJsonDepth = 64;

// The byte offset of the first '[' or '{' nested deeper than kMaxJsonDepth, if any (strings are
// skipped; the text need not be valid JSON).
std::optional<std::size_t> too_deep_at(const std::string& text);

// "LINE:COLUMN" (1-based) of byte offset `byte` in `text`.
std::string line_column(const std::string& text, std::size_t byte);

// Parses a pipeline file's text; throws PipelineError "SOURCE:LINE:COL: ..." for invalid JSON,
// numbers out of double range and nesting deeper than kMaxJsonDepth.
nlohmann::json parse_json_text(const std::string& text, const std::string& source);

// `text` cut to at most `max` characters ("..." appended), so an error line stays one line.
std::string clipped(const std::string& text, std::size_t max = 80);
// A value's JSON text for messages, clipped.
std::string shown(const nlohmann::json& value);

}  // namespace cloudforge::pipeline::detail
