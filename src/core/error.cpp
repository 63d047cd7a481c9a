#include "cloudforge/core/error.hpp"

#include <utility>

namespace cloudforge {
namespace {

std::string format_io(const std::string& file, PositionKind kind, std::uint64_t position,
                      const std::string& message) {
  switch (kind) {
    case PositionKind::Line:
      return file + ":" + std::to_string(position) + ": " + message;
    case PositionKind::Byte:
      return file + ": byte " + std::to_string(position) + ": " + message;
    case PositionKind::None:
      break;
  }
  return file + ": " + message;
}

}  // namespace

IoError::IoError(std::string file, std::string message)
    : IoError(std::move(file), PositionKind::None, 0, std::move(message)) {}

IoError::IoError(std::string file, PositionKind kind, std::uint64_t position, std::string message)
    : Error(format_io(file, kind, position, message)),
      file_(std::move(file)),
      kind_(kind),
      position_(position),
      detail_(std::move(message)) {}

InvalidArgument::InvalidArgument(std::string option, std::string message)
    : Error(option + ": " + message), option_(std::move(option)) {}

}  // namespace cloudforge
