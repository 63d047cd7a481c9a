#include "io/ply/ply_header.hpp"

#include <algorithm>
#include <array>
#include <utility>

#include "cloudforge/core/error.hpp"
#include "io/text_scan.hpp"

namespace cloudforge::io::detail {
namespace {

struct TypeName {
  std::string_view name;
  ScalarType type;
};

constexpr std::array<TypeName, 18> kTypeNames{{
    {"char", ScalarType::Int8},
    {"int8", ScalarType::Int8},
    {"uchar", ScalarType::UInt8},
    {"uint8", ScalarType::UInt8},
    {"short", ScalarType::Int16},
    {"int16", ScalarType::Int16},
    {"ushort", ScalarType::UInt16},
    {"uint16", ScalarType::UInt16},
    {"int", ScalarType::Int32},
    {"int32", ScalarType::Int32},
    {"uint", ScalarType::UInt32},
    {"uint32", ScalarType::UInt32},
    {"float", ScalarType::Float32},
    {"float32", ScalarType::Float32},
    {"double", ScalarType::Float64},
    {"float64", ScalarType::Float64},
    {"int64", ScalarType::Int64},
    {"uint64", ScalarType::UInt64},
}};

// Collects the header while remembering the current line for error messages.
class HeaderParser {
 public:
  HeaderParser(std::span<const std::byte> bytes, std::string_view file)
      : scanner_(bytes), file_(file) {}

  PlyHeader parse() {
    expect_magic();
    std::string_view line;
    while (scanner_.next(line)) {
      split_tokens(line, tokens_);
      if (tokens_.empty()) continue;  // tolerate blank lines
      if (tokens_[0] == "end_header") return finish();
      parse_line(line);
    }
    fail("missing end_header (the header ends at the end of the file)");
  }

 private:
  [[noreturn]] void fail(const std::string& message) const {
    const std::size_t line = std::max<std::size_t>(scanner_.line_number(), 1);
    throw IoError(std::string(file_), PositionKind::Line, line, message);
  }

  void expect_magic() {
    std::string_view line;
    if (!scanner_.next(line)) fail("empty file, expected \"ply\"");
    if (trim(line) != "ply") fail("not a PLY file: the first line must be \"ply\"");
  }

  void parse_line(std::string_view line) {
    const std::string_view keyword = tokens_[0];
    if (keyword == "format") return parse_format();
    if (keyword == "comment" || keyword == "obj_info") return parse_comment(line, keyword);
    if (keyword == "element") return parse_element();
    if (keyword == "property") return parse_property();
    fail("unknown header keyword \"" + std::string(keyword) + "\"");
  }

  void parse_format() {
    if (seen_format_) fail("second format line");
    if (tokens_.size() != 3) fail("format line must read \"format ENCODING 1.0\"");
    const std::string_view encoding = tokens_[1];
    if (encoding == "ascii") {
      header_.encoding = Encoding::Ascii;
    } else if (encoding == "binary_little_endian") {
      header_.encoding = Encoding::Binary;
    } else if (encoding == "binary_big_endian") {
      header_.encoding = Encoding::BinaryBigEndian;
    } else {
      fail("unknown format \"" + std::string(encoding) +
           "\" (expected ascii, binary_little_endian or binary_big_endian)");
    }
    if (tokens_[2] != "1.0" && tokens_[2] != "1") {
      fail("unsupported PLY version \"" + std::string(tokens_[2]) + "\" (expected 1.0)");
    }
    header_.version = "1.0";
    seen_format_ = true;
  }

  void parse_comment(std::string_view line, std::string_view keyword) {
    const std::size_t start = line.find(keyword) + keyword.size();
    header_.comments.emplace_back(trim(line.substr(start)));
  }

  void parse_element() {
    if (tokens_.size() != 3) fail("element line must read \"element NAME COUNT\"");
    std::uint64_t count = 0;
    if (!parse_number(tokens_[2], count)) {
      fail("element " + std::string(tokens_[1]) + " has an invalid count \"" +
           std::string(tokens_[2]) + "\"");
    }
    if (header_.find(tokens_[1]) != nullptr) {
      fail("element " + std::string(tokens_[1]) + " is declared twice");
    }
    PlyElement element;
    element.name = std::string(tokens_[1]);
    element.count = count;
    element.line = scanner_.line_number();
    header_.elements.push_back(std::move(element));
  }

  void parse_property() {
    if (header_.elements.empty()) fail("property before any element");
    PlyElement& element = header_.elements.back();
    PlyProperty property;
    if (tokens_.size() >= 2 && tokens_[1] == "list") {
      if (tokens_.size() != 5) fail("list property must read \"property list COUNT ITEM NAME\"");
      property.is_list = true;
      property.count_type = type_at(2);
      if (is_floating(property.count_type)) fail("list count type must be an integer type");
      property.type = type_at(3);
      property.name = std::string(tokens_[4]);
    } else {
      if (tokens_.size() != 3) fail("property line must read \"property TYPE NAME\"");
      property.type = type_at(1);
      property.name = std::string(tokens_[2]);
    }
    if (element.find(property.name) != nullptr) {
      fail("property " + property.name + " appears twice in element " + element.name);
    }
    element.properties.push_back(std::move(property));
  }

  ScalarType type_at(std::size_t token) const {
    const auto type = ply_type_from_name(tokens_[token]);
    if (!type) fail("unknown type \"" + std::string(tokens_[token]) + "\"");
    return *type;
  }

  PlyHeader finish() {
    if (!seen_format_) fail("end_header before any format line");
    header_.data_offset = scanner_.offset();
    header_.header_lines = scanner_.line_number();
    return std::move(header_);
  }

  LineScanner scanner_;
  std::string_view file_;
  std::vector<std::string_view> tokens_;
  PlyHeader header_;
  bool seen_format_ = false;
};

}  // namespace

bool PlyElement::has_lists() const {
  return std::any_of(properties.begin(), properties.end(),
                     [](const PlyProperty& p) { return p.is_list; });
}

std::size_t PlyElement::scalar_stride() const {
  std::size_t stride = 0;
  for (const PlyProperty& p : properties) stride += p.is_list ? 0 : scalar_size(p.type);
  return stride;
}

std::size_t PlyElement::min_binary_row_size() const {
  std::size_t size = 0;
  for (const PlyProperty& p : properties) size += scalar_size(p.is_list ? p.count_type : p.type);
  return size;
}

const PlyProperty* PlyElement::find(std::string_view property) const {
  for (const PlyProperty& p : properties) {
    if (p.name == property) return &p;
  }
  return nullptr;
}

const PlyElement* PlyHeader::find(std::string_view element) const {
  for (const PlyElement& e : elements) {
    if (e.name == element) return &e;
  }
  return nullptr;
}

PlyHeader parse_ply_header(std::span<const std::byte> bytes, std::string_view file) {
  return HeaderParser(bytes, file).parse();
}

std::optional<ScalarType> ply_type_from_name(std::string_view name) {
  for (const TypeName& t : kTypeNames) {
    if (t.name == name) return t.type;
  }
  return std::nullopt;
}

std::string_view ply_type_name(ScalarType type) {
  switch (type) {
    case ScalarType::Int8:
      return "char";
    case ScalarType::UInt8:
      return "uchar";
    case ScalarType::Int16:
      return "short";
    case ScalarType::UInt16:
      return "ushort";
    case ScalarType::Int32:
      return "int";
    case ScalarType::UInt32:
      return "uint";
    case ScalarType::Int64:
      return "int64";
    case ScalarType::UInt64:
      return "uint64";
    case ScalarType::Float32:
      return "float";
    case ScalarType::Float64:
      return "double";
  }
  return "float";
}

}  // namespace cloudforge::io::detail
