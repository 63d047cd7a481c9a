#pragma once
// The output flags every command that writes a cloud or mesh file shares (convert, sample,
// filter, normals, features): --ascii / --binary / --compressed / --big-endian and --force.
#include <string>

#include "cli_context.hpp"
#include "cloudforge/io/io.hpp"

namespace cloudforge::cli {

struct WriteFlags {
  bool ascii = false, binary = false, compressed = false, big_endian = false;
  bool force = false;
};

// Adds the four mutually exclusive encoding flags and --force to `sub`.
void add_encoding_flags(CLI::App* sub, WriteFlags& flags);
void add_force_flag(CLI::App* sub, WriteFlags& flags);
inline void add_write_flags(CLI::App* sub, WriteFlags& flags) {
  add_encoding_flags(sub, flags);
  add_force_flag(sub, flags);
}

// WriteOptions for writing `output`: the encoding checked against its format now, before any
// input is read (InvalidArgument naming the flag, e.g. "--binary: OBJ ..."), --force, and notes
// about what the format cannot store printed with note() (so --quiet silences them).
WriteOptions write_options(const WriteFlags& flags, const std::string& output,
                           const GlobalOptions& global);

}  // namespace cloudforge::cli
