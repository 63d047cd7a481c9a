// The tool's id in every stage key: version and the linker's build id, so that results made by
// another build are never reused.
#include <link.h>

#include <cstring>

#include "cloudforge/pipeline/executor.hpp"
#include "pipeline/run_store.hpp"

#ifndef CLOUDFORGE_VERSION
#define CLOUDFORGE_VERSION "unknown"
#endif

namespace cloudforge::pipeline {
namespace {

struct Search {
  std::uintptr_t address;  // of code in the object we look for
  std::string id;
};

// The NT_GNU_BUILD_ID note of the loaded object that holds `search->address`.
int find_build_id(dl_phdr_info* info, std::size_t, void* data) {
  auto* search = static_cast<Search*>(data);
  bool holds = false;
  for (int i = 0; i < info->dlpi_phnum; ++i) {
    const ElfW(Phdr)& ph = info->dlpi_phdr[i];
    const std::uintptr_t begin = info->dlpi_addr + ph.p_vaddr;
    if (ph.p_type == PT_LOAD && search->address >= begin && search->address < begin + ph.p_memsz)
      holds = true;
  }
  if (!holds) return 0;
  for (int i = 0; i < info->dlpi_phnum; ++i) {
    const ElfW(Phdr)& ph = info->dlpi_phdr[i];
    if (ph.p_type != PT_NOTE) continue;
    const auto* p = reinterpret_cast<const unsigned char*>(info->dlpi_addr + ph.p_vaddr);
    const unsigned char* end = p + ph.p_memsz;
    while (p + sizeof(ElfW(Nhdr)) <= end) {
      ElfW(Nhdr) note;
      std::memcpy(&note, p, sizeof(note));
      const unsigned char* name = p + sizeof(note);
      const unsigned char* desc = name + ((note.n_namesz + 3) & ~3u);
      if (note.n_type == NT_GNU_BUILD_ID && note.n_namesz == 4 && std::memcmp(name, "GNU", 4) == 0)
        for (unsigned j = 0; j < note.n_descsz; ++j) {
          char hex[3];
          std::snprintf(hex, sizeof(hex), "%02x", desc[j]);
          search->id += hex;
        }
      p = desc + ((note.n_descsz + 3) & ~3u);
    }
  }
  return 1;
}

std::string compute_build_id() {
  Search search{reinterpret_cast<std::uintptr_t>(&find_build_id), {}};
  dl_iterate_phdr(find_build_id, &search);
  if (search.id.empty()) {
    // Linked without --build-id: the executable's own bytes identify the build.
    try {
      search.id = "exe-" + detail::key_text(detail::hash_file("/proc/self/exe"));
    } catch (const std::exception&) {
      search.id = "unidentified";
    }
  }
  return "cloudforge " CLOUDFORGE_VERSION " build " + search.id;
}

}  // namespace

const std::string& tool_build_id() {
  static const std::string id = compute_build_id();
  return id;
}

}  // namespace cloudforge::pipeline
