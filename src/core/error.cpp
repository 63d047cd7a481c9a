#include "cloudforge/core/error.hpp"

#include <utility>

#include "cloudforge/core/printable.hpp"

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

// File names and messages quote file bytes: escaped once here, for every reader and writer.
IoError::IoError(std::string file, PositionKind kind, std::uint64_t position, std::string message)
    : Error(format_io(printable(file), kind, position, printable(message))),
      file_(std::move(file)),
      kind_(kind),
      position_(position),
      detail_(printable(message)) {}

InvalidArgument::InvalidArgument(std::string option, std::string message)
    : Error(option + ": " + message), option_(std::move(option)) {}

}  // namespace cloudforge
