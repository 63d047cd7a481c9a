#include "pipeline/json_text.hpp"

#include "cloudforge/core/json_depth.hpp"
#include "cloudforge/pipeline/pipeline.hpp"

namespace cloudforge::pipeline::detail {
namespace {

using nlohmann::json;

// The library's DOM builder, keeping the byte position and message of the first error instead of
// throwing an exception without one (number overflow, out_of_range.406, has no position).
class PositionedDom : public nlohmann::detail::json_sax_dom_parser<json> {
 public:
  explicit PositionedDom(json& result) : json_sax_dom_parser(result, false) {}
  template <class Exception>
  bool parse_error(std::size_t position, const std::string&, const Exception& ex) {
    failed = true;
    byte = position;
    message = ex.what();
    id = ex.id;
    return false;
  }
  bool failed = false;
  std::size_t byte = 0;
  std::string message;
  int id = 0;
};

// nlohmann's "[json.exception.parse_error.101] parse error at line 1, column 2: syntax error ..."
// without the prefix, which repeats the position we print first.
std::string bare_message(const std::string& what) {
  std::size_t at = what.find("] ");
  std::string m = at == std::string::npos ? what : what.substr(at + 2);
  const std::size_t colon = m.find(": ");
  if (m.rfind("parse error", 0) == 0 && colon != std::string::npos) m = m.substr(colon + 2);
  return m;
}

}  // namespace

std::optional<std::size_t> too_deep_at(const std::string& text) {
  return json_too_deep_at(text, kMaxJsonDepth);
}

std::string line_column(const std::string& text, std::size_t byte) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n')
      ++line, column = 1;
    else
      ++column;
  }
  return std::to_string(line) + ":" + std::to_string(column);
}

json parse_json_text(const std::string& text, const std::string& source) {
  if (auto at = too_deep_at(text)) {
    throw PipelineError(source + ":" + line_column(text, *at),
                        "JSON nesting deeper than " + std::to_string(kMaxJsonDepth) +
                            " levels at byte " + std::to_string(*at) + " (a pipeline needs a few)");
  }
  json root;
  PositionedDom dom(root);
  json::sax_parse(text, &dom);
  if (dom.failed) {
    // The lexer's position is one past the offending character.
    const std::size_t at = dom.byte == 0 ? 0 : dom.byte - 1;
    std::string message = clipped(bare_message(dom.message), 160);
    if (dom.id == 406) message += " (expected a number within about ±1.8e308)";
    throw PipelineError(source + ":" + line_column(text, at), "invalid JSON: " + message);
  }
  return root;
}

std::string clipped(const std::string& text, std::size_t max) {
  if (text.size() <= max) return text;
  std::size_t cut = max;
  // Never split a UTF-8 sequence: back up to the start of the character.
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return text.substr(0, cut) + "...";
}

std::string shown(const json& value) {
  return clipped(value.dump(-1, ' ', false, json::error_handler_t::replace));
}

}  // namespace cloudforge::pipeline::detail
