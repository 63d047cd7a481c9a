#include "write_flags.hpp"

#include "cloudforge/core/error.hpp"

namespace cloudforge::cli {

void add_encoding_flags(CLI::App* sub, WriteFlags& flags) {
  auto* ascii = sub->add_flag("--ascii", flags.ascii, "Text data (PCD ascii, PLY ascii)");
  auto* binary =
      sub->add_flag("--binary", flags.binary, "Binary data (the default; PLY little endian)");
  auto* compressed = sub->add_flag("--compressed", flags.compressed, "PCD binary_compressed (LZF)");
  auto* big = sub->add_flag("--big-endian", flags.big_endian, "PLY binary_big_endian");
  ascii->excludes(binary)->excludes(compressed)->excludes(big);
  binary->excludes(compressed)->excludes(big);
  compressed->excludes(big);
}

void add_force_flag(CLI::App* sub, WriteFlags& flags) {
  sub->add_flag("--force", flags.force, "Replace an output file even when it is read-only");
}

WriteOptions write_options(const WriteFlags& flags, const std::string& output,
                           const GlobalOptions& global) {
  WriteOptions w;
  std::string flag = "encoding";
  if (flags.ascii) w.encoding = Encoding::Ascii, flag = "--ascii";
  if (flags.binary) w.encoding = Encoding::Binary, flag = "--binary";
  if (flags.compressed) w.encoding = Encoding::Compressed, flag = "--compressed";
  if (flags.big_endian) w.encoding = Encoding::BinaryBigEndian, flag = "--big-endian";
  const FileFormat format = format_from_extension(output);
  try {
    check_encoding(format, w.encoding);
  } catch (const InvalidArgument& e) {
    // The library names `encoding`; the user typed a flag.
    const std::string detail(std::string_view(e.what()).substr(e.option().size() + 2));
    throw InvalidArgument(flag, output + ": " + detail);
  }
  w.force = flags.force;
  w.notes = [&global](const std::string& text) { note(global, "note: " + text); };
  return w;
}

}  // namespace cloudforge::cli
