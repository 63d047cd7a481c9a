#pragma once
// A text file's lines split into blank-separated words, with checked number parsing and
// "file:line: ..." errors (internal to sfm/: the COLMAP text reader).
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "cloudforge/core/error.hpp"

namespace cloudforge::sfm::detail {

// One file's lines, each split into blank-separated words, with its name for messages.
class Lines {
 public:
  Lines(std::string_view text, std::string name) : text_(text), name_(std::move(name)) {}
  // The next line (false at the end); comment lines are skipped unless `raw`.
  bool next(bool raw = false) {
    while (pos_ <= text_.size()) {
      if (pos_ == text_.size() && (pos_ == 0 || text_[pos_ - 1] == '\n')) {
        pos_ = text_.size() + 1;
        return false;
      }
      const std::size_t end = std::min(text_.find('\n', pos_), text_.size());
      std::string_view line = text_.substr(pos_, end - pos_);
      pos_ = end + 1;
      ++number_;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      split(line);
      if (raw || (!words_.empty() && words_[0][0] != '#')) return true;
    }
    return false;
  }
  const std::vector<std::string_view>& words() const { return words_; }
  std::string_view line() const { return line_; }
  [[noreturn]] void fail(const std::string& what) const {
    throw IoError(name_, PositionKind::Line, number_, what);
  }
  std::uint64_t number() const { return number_; }
  const std::string& name() const { return name_; }

  double real(std::size_t i, const char* what) const {
    const std::string_view w = word(i, what);
    double v = 0;
    const auto [p, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (ec != std::errc() || p != w.data() + w.size() || !std::isfinite(v)) {
      fail(std::string("expected ") + what + " (a finite number), got '" + std::string(w) + "'");
    }
    return v;
  }
  std::uint64_t integer(std::size_t i, const char* what, std::uint64_t lo, std::uint64_t hi) const {
    const std::string_view w = word(i, what);
    std::uint64_t v = 0;
    const auto [p, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (ec != std::errc() || p != w.data() + w.size() || v < lo || v > hi) {
      fail(std::string("expected ") + what + " (an integer in " + std::to_string(lo) + ".." +
           std::to_string(hi) + "), got '" + std::string(w) + "'");
    }
    return v;
  }
  std::string_view word(std::size_t i, const char* what) const {
    if (i >= words_.size()) fail(std::string("expected ") + what + ", the line ends");
    return words_[i];
  }

 private:
  void split(std::string_view line) {
    line_ = line;
    words_.clear();
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      const std::size_t b = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      if (i > b) words_.push_back(line.substr(b, i - b));
    }
  }
  std::string_view text_;
  std::string name_;
  std::size_t pos_ = 0;
  std::uint64_t number_ = 0;
  std::string_view line_;
  std::vector<std::string_view> words_;
};

}  // namespace cloudforge::sfm::detail
