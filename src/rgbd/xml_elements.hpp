#pragma once
// A minimal reader for the small XML calibration files depth-camera tools write: nested elements
// with text, attributes skipped, comments / declarations / processing instructions ignored,
// several root elements allowed (PCL's intrinsics.xml has two). No entities, no CDATA (internal
// to rgbd/).
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace cloudforge::rgbd::detail {

struct XmlElement {
  std::string name;
  std::string text;      // the character data directly inside, trimmed
  std::size_t line = 0;  // 1-based line of the start tag
  std::vector<XmlElement> children;

  // The first child called `name`, or nullptr.
  const XmlElement* child(std::string_view child_name) const;
};

// The root elements of `text`; throws IoError naming `file` and the line for malformed markup
// (unclosed or mismatched tags, nesting deeper than 16, text outside any element).
std::vector<XmlElement> parse_xml_elements(std::string_view text, const std::string& file);

}  // namespace cloudforge::rgbd::detail
