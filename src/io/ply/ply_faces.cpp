// PLY faces: the parts of the face builder and the face readers that run once per element or
// only on an error, kept out of the per-row code in ply_faces.hpp.
#include "io/ply/ply_faces.hpp"

#include "core/fresh_array.hpp"

namespace cloudforge::io::detail::ply {

using core::detail::advise_huge_pages;

void FaceBuilder::reserve(std::uint64_t faces, bool with_uvs) {
  if (!keep_) return;
  out_.triangles.reserve(static_cast<std::size_t>(faces));
  advise_huge_pages(out_.triangles.data(), out_.triangles.capacity() * sizeof(Triangle));
  if (!with_uvs) return;
  out_.uvs.reserve(3 * static_cast<std::size_t>(faces));
  advise_huge_pages(out_.uvs.data(), out_.uvs.capacity() * sizeof(Eigen::Vector2f));
}

std::string face_too_small(std::uint64_t face, std::uint64_t corners) {
  return "face " + std::to_string(face) + " has " + std::to_string(corners) +
         " vertices; a face needs at least 3";
}

}  // namespace cloudforge::io::detail::ply
