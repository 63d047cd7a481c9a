// Recursive descent over the markup, depth-limited so hostile nesting cannot exhaust the stack.
#include "rgbd/xml_elements.hpp"

#include <algorithm>

#include "cloudforge/core/error.hpp"

namespace cloudforge::rgbd::detail {
namespace {

constexpr int kMaxDepth = 16;

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

bool is_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-' || c == '.' || c == ':';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  std::vector<XmlElement> roots() {
    std::vector<XmlElement> out;
    while (true) {
      const std::string_view stray = trim(text_until_markup());
      if (!stray.empty()) fail("text outside any element");
      if (pos_ >= text_.size()) return out;
      if (skip_special()) continue;
      if (peek(1) == '/') fail("closing tag without an opening one");
      out.push_back(element(0));
    }
  }

 private:
  [[noreturn]] void fail(const std::string& message) const {
    throw IoError(file_, PositionKind::Line, line_at(pos_), message);
  }
  std::size_t line_at(std::size_t pos) const {
    const std::size_t end = std::min(pos, text_.size());
    return 1 + static_cast<std::size_t>(std::count(
                   text_.begin(), text_.begin() + static_cast<std::ptrdiff_t>(end), '\n'));
  }
  char peek(std::size_t ahead) const {
    return pos_ + ahead < text_.size() ? text_[pos_ + ahead] : '\0';
  }
  // Text up to the next '<' (or the end); pos_ left on the '<'.
  std::string_view text_until_markup() {
    const std::size_t start = pos_;
    pos_ = std::min(text_.find('<', pos_), text_.size());
    return text_.substr(start, pos_ - start);
  }
  void skip_past(std::string_view end, const char* what) {
    const std::size_t at = text_.find(end, pos_);
    if (at == std::string_view::npos) fail(std::string("unterminated ") + what);
    pos_ = at + end.size();
  }
  // Skips a comment, declaration or processing instruction at pos_; false when none is there.
  bool skip_special() {
    if (text_.substr(pos_, 4) == "<!--") {
      skip_past("-->", "comment");
    } else if (peek(1) == '?') {
      skip_past("?>", "processing instruction");
    } else if (peek(1) == '!') {
      skip_past(">", "declaration");
    } else {
      return false;
    }
    return true;
  }
  std::string tag_name() {
    const std::size_t start = pos_;
    while (pos_ < text_.size() && is_name_char(text_[pos_])) ++pos_;
    if (pos_ == start) fail("malformed tag");
    return std::string(text_.substr(start, pos_ - start));
  }
  // At '<' of a start tag: the element with everything inside it.
  XmlElement element(int depth) {
    if (depth >= kMaxDepth) fail("elements nested deeper than " + std::to_string(kMaxDepth));
    XmlElement e;
    e.line = line_at(pos_);
    ++pos_;
    e.name = tag_name();
    const std::size_t close = text_.find('>', pos_);
    if (close == std::string_view::npos) fail("unterminated tag <" + e.name + ">");
    const bool self_closing = close > pos_ && text_[close - 1] == '/';
    pos_ = close + 1;
    if (self_closing) return e;
    std::string text;
    while (true) {
      text += text_until_markup();
      if (pos_ >= text_.size()) fail("<" + e.name + "> is never closed");
      if (skip_special()) continue;
      if (peek(1) == '/') {
        pos_ += 2;
        const std::string name = tag_name();
        if (name != e.name) fail("</" + name + "> closes <" + e.name + ">");
        skip_past(">", "closing tag");
        e.text = std::string(trim(text));
        return e;
      }
      e.children.push_back(element(depth + 1));
    }
  }

  std::string_view text_;
  const std::string& file_;
  std::size_t pos_ = 0;
};

}  // namespace

const XmlElement* XmlElement::child(std::string_view child_name) const {
  for (const XmlElement& c : children) {
    if (c.name == child_name) return &c;
  }
  return nullptr;
}

std::vector<XmlElement> parse_xml_elements(std::string_view text, const std::string& file) {
  return Parser(text, file).roots();
}

}  // namespace cloudforge::rgbd::detail
