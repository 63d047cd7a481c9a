// Peeking at a PLY header for its faces, without reading the file.
#include <fstream>
#include <sstream>
#include <string>

#include "cloudforge/io/ply/ply.hpp"

namespace cloudforge {

// A PLY header declaring at least one face (the header only: at most 64 KiB are read).
bool ply_declares_faces(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  std::string line;
  for (std::size_t read = 0; in && read < 65536 && std::getline(in, line);
       read += line.size() + 1) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line == "end_header") break;
    std::istringstream words(line);
    std::string element, name;
    long long count = 0;
    if (words >> element >> name >> count && element == "element" && name == "face")
      return count > 0;
    if (words && element == "element" && name == "tristrips" && count > 0) return true;
  }
  return false;
}

}  // namespace cloudforge
