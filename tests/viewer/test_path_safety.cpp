// Path checks: traversal, encoded traversal (after URL decoding), symlinks out of the root.
#include <gtest/gtest.h>

#include <fstream>

#include "cloudforge/viewer/path_safety.hpp"
#include "support/test_support.hpp"

namespace cloudforge::viewer {
namespace {

namespace fs = std::filesystem;

struct ServedTree {
  test::TempDir dir;
  fs::path root = dir.path() / "root";
  ServedTree() {
    fs::create_directories(root / "sub");
    std::ofstream(root / "sub" / "a.pcd") << "x";
    std::ofstream(dir.path() / "secret.txt") << "secret";
    fs::create_symlink(dir.path() / "secret.txt", root / "escape.txt");
    fs::create_symlink(dir.path(), root / "escape_dir");
    fs::create_symlink(root / "sub" / "a.pcd", root / "inside_link.pcd");
  }
};

TEST(PathSafety, ResolvesFilesInsideTheRoot) {
  ServedTree t;
  const auto a = resolve_under_root(t.root, "/sub/a.pcd");
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(*a, fs::canonical(t.root / "sub" / "a.pcd"));
  EXPECT_TRUE(resolve_under_root(t.root, "sub/./a.pcd").has_value());
  EXPECT_TRUE(resolve_under_root(t.root, "inside_link.pcd").has_value());
  EXPECT_TRUE(resolve_under_root(t.root, "").has_value());  // the root itself (for listings)
}

TEST(PathSafety, RefusesTraversal) {
  ServedTree t;
  EXPECT_FALSE(resolve_under_root(t.root, "/../secret.txt"));
  EXPECT_FALSE(resolve_under_root(t.root, "sub/../../secret.txt"));
  EXPECT_FALSE(resolve_under_root(t.root, "sub/../a.pcd"));  // `..` is refused even inside
  EXPECT_FALSE(resolve_under_root(t.root, (t.dir.path() / "secret.txt").string() + "/"));
  EXPECT_FALSE(resolve_under_root(t.root, "..\\secret.txt"));
  EXPECT_FALSE(resolve_under_root(t.root, std::string("sub/a.pcd\0x", 11)));
  EXPECT_FALSE(resolve_under_root(t.root, "missing.pcd"));
}

TEST(PathSafety, RefusesSymlinksOutOfTheRoot) {
  ServedTree t;
  EXPECT_FALSE(resolve_under_root(t.root, "escape.txt"));
  EXPECT_FALSE(resolve_under_root(t.root, "escape_dir/secret.txt"));
  EXPECT_FALSE(resolve_under_root(t.root, "escape_dir"));
}

// Files a pipeline names need not exist yet (a writer's output): the existing part is resolved.
TEST(PathSafety, ConfinesFilesThatNeedNotExist) {
  ServedTree t;
  const fs::path root = fs::canonical(t.root);
  EXPECT_EQ(confine_under_root(t.root, "sub/a.pcd"), root / "sub" / "a.pcd");
  EXPECT_EQ(confine_under_root(t.root, "new/folder/out.ply"), root / "new" / "folder" / "out.ply");
  EXPECT_EQ(confine_under_root(t.root, (root / "out.ply").string()), root / "out.ply");
  EXPECT_EQ(confine_under_root(t.root, "inside_link.pcd"), root / "sub" / "a.pcd");
  EXPECT_FALSE(confine_under_root(t.root, "../out.ply"));
  EXPECT_FALSE(confine_under_root(t.root, "sub/../a.pcd"));  // `..` is refused even inside
  EXPECT_FALSE(confine_under_root(t.root, (t.dir.path() / "out.ply").string()));
  EXPECT_FALSE(confine_under_root(t.root, "escape_dir/new.ply"));  // a link out, then more
  EXPECT_FALSE(confine_under_root(t.root, "escape.txt"));
  EXPECT_FALSE(confine_under_root(t.root, std::string("a\0b", 3)));
  EXPECT_FALSE(confine_under_root(t.root, ""));
}

TEST(PathSafety, IsInsideComparesWholeComponents) {
  EXPECT_TRUE(is_inside("/srv/data", "/srv/data/a.pcd"));
  EXPECT_TRUE(is_inside("/srv/data", "/srv/data"));
  EXPECT_FALSE(is_inside("/srv/data", "/srv/database/a.pcd"));
  EXPECT_FALSE(is_inside("/srv/data", "/srv"));
}

TEST(ContentTypes, FollowTheExtension) {
  EXPECT_EQ(content_type_for("index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(content_type_for("app.JS"), "text/javascript; charset=utf-8");
  EXPECT_EQ(content_type_for("style.css"), "text/css; charset=utf-8");
  EXPECT_EQ(content_type_for("shot.png"), "image/png");
  EXPECT_EQ(content_type_for("scan.pcd"), "application/octet-stream");
}

// A dangling link does not "exist", so weakly_canonical keeps it as a plain name inside the root;
// a writer then follows it and creates the file it names, outside.
TEST(PathSafety, RefusesDanglingLinksThatAWriterWouldFollowOut) {
  ServedTree t;
  fs::create_symlink(t.dir.path() / "created_outside.ply", t.root / "dangling.ply");
  fs::create_symlink(t.dir.path() / "no_folder", t.root / "dangling_dir");
  EXPECT_FALSE(confine_under_root(t.root, "dangling.ply"));
  EXPECT_FALSE(confine_under_root(t.root, (t.root / "dangling.ply").string()));
  EXPECT_FALSE(confine_under_root(t.root, "dangling_dir/out.ply"));
}

}  // namespace
}  // namespace cloudforge::viewer
