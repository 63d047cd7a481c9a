#pragma once
// Text from files made safe to print on a terminal.
#include <string>
#include <string_view>

namespace cloudforge {

// `bytes` with control characters (C0, DEL, C1) and bytes that are not valid UTF-8 written as
// escapes (\x1b, \t, \n, \r, \xff), so a file's bytes in an error message can neither move the
// cursor nor recolour the terminal; valid UTF-8 text is kept as is. Cost: O(size).
std::string printable(std::string_view bytes);

}  // namespace cloudforge
