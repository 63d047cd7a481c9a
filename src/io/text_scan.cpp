#include "io/text_scan.hpp"

#include <cmath>
#include <limits>

namespace cloudforge::io::detail {
namespace {

template <typename T>
bool parse_float(std::string_view token, T& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* first = token.data();
  const char* last = first + token.size();
  auto [ptr, ec] = std::from_chars(first, last, value);
  if (ptr != last) return false;
  // Out-of-range values become +-inf or 0 rather than failing the whole file.
  if (ec == std::errc::result_out_of_range) {
    const bool negative = token.front() == '-';
    const bool tiny = token.find_first_of("eE") != std::string_view::npos &&
                      token.find("e-") != std::string_view::npos;
    value = tiny ? T(0)
                 : (negative ? -std::numeric_limits<T>::infinity()
                             : std::numeric_limits<T>::infinity());
    return true;
  }
  return ec == std::errc();
}

template <typename T>
bool parse_integer(std::string_view token, T& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && ptr == token.data() + token.size();
}

template <typename T>
void append_float(std::string& out, T value) {
  if (std::isnan(value)) {
    out += "nan";
    return;
  }
  char buffer[64];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  (void)ec;
  out.append(buffer, ptr);
}

template <typename T>
void append_integer(std::string& out, T value) {
  char buffer[32];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  (void)ec;
  out.append(buffer, ptr);
}

}  // namespace

bool LineScanner::next(std::string_view& line) {
  if (pos_ >= text_.size()) return false;
  const std::size_t end = text_.find('\n', pos_);
  const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
  line = text_.substr(pos_, stop - pos_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ = end == std::string_view::npos ? text_.size() : end + 1;
  ++line_;
  return true;
}

void split_tokens(std::string_view line, std::vector<std::string_view>& out, bool csv) {
  out.clear();
  std::size_t i = 0;
  const std::size_t n = line.size();
  auto is_sep = [csv](char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v' ||
           (csv && (c == ',' || c == ';'));
  };
  while (i < n) {
    while (i < n && is_sep(line[i])) ++i;
    const std::size_t start = i;
    while (i < n && !is_sep(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
}

std::string_view trim(std::string_view s) {
  const std::size_t b = s.find_first_not_of(" \t\r\n\f\v");
  if (b == std::string_view::npos) return {};
  const std::size_t e = s.find_last_not_of(" \t\r\n\f\v");
  return s.substr(b, e - b + 1);
}

std::string lowercase(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

bool parse_number(std::string_view token, float& value) {
  return parse_float(token, value);
}
bool parse_number(std::string_view token, double& value) {
  return parse_float(token, value);
}
bool parse_number(std::string_view token, std::int64_t& value) {
  return parse_integer(token, value);
}
bool parse_number(std::string_view token, std::uint64_t& value) {
  return parse_integer(token, value);
}

void append_number(std::string& out, float value) {
  append_float(out, value);
}
void append_number(std::string& out, double value) {
  append_float(out, value);
}
void append_number(std::string& out, std::int64_t value) {
  append_integer(out, value);
}
void append_number(std::string& out, std::uint64_t value) {
  append_integer(out, value);
}

}  // namespace cloudforge::io::detail
