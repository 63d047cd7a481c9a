#pragma once
// Error types thrown by every cloudforge library function.
#include <cstdint>
#include <stdexcept>
#include <string>

namespace cloudforge {

// Base of every error cloudforge throws; what() is a complete one-line message.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where in a file a problem was found.
enum class PositionKind : std::uint8_t { None, Line, Byte };

// A file could not be read or written. what() reads "file:LINE: message" or
// "file: byte N: message".
class IoError : public Error {
 public:
  IoError(std::string file, std::string message);
  IoError(std::string file, PositionKind kind, std::uint64_t position, std::string message);

  const std::string& file() const { return file_; }
  PositionKind position_kind() const { return kind_; }
  std::uint64_t position() const { return position_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string file_;
  PositionKind kind_ = PositionKind::None;
  std::uint64_t position_ = 0;
  std::string detail_;
};

// An option is outside its allowed range. what() names the option.
class InvalidArgument : public Error {
 public:
  InvalidArgument(std::string option, std::string message);
  const std::string& option() const { return option_; }

 private:
  std::string option_;
};

// A long operation stopped because its cancellation flag was raised.
class Cancelled : public Error {
 public:
  Cancelled() : Error("operation cancelled") {}
};

}  // namespace cloudforge
