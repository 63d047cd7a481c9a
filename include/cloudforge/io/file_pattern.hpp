#pragma once
// File lists from a name pattern: a frame sequence given as "frames/*_depth.png".
#include <string>
#include <string_view>
#include <vector>

namespace cloudforge {

// True when `name` matches `pattern`, where * stands for any run of characters (also none) and ?
// for one; every other character stands for itself (byte for byte, case-sensitive).
bool matches_pattern(std::string_view name, std::string_view pattern);

// The files of the pattern's folder whose names match its last component (each a regular file
// or a link to one; any other match is an IoError naming it), sorted by name (byte order:
// frame_0002 before frame_0010 when zero-padded); a pattern without * or ? is that one file.
// Wildcards in a folder component are not expanded. Throws IoError naming the pattern when its
// folder cannot be listed or nothing matches.
std::vector<std::string> match_files(const std::string& pattern);

}  // namespace cloudforge
