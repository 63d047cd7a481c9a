#include "cloudforge/search/kdtree.hpp"

#include <algorithm>

#include <nanoflann.hpp>

namespace cloudforge {
namespace {

// nanoflann's dataset interface over the finite points, addressed through an index table.
struct FinitePoints {
  std::span<const Eigen::Vector3f> points;
  std::vector<std::uint32_t> ids;  // position in `points` of each indexed point

  std::size_t kdtree_get_point_count() const { return ids.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[ids[i]][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};

using Index = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<float, FinitePoints, float, std::uint32_t>, FinitePoints, 3,
    std::uint32_t>;

}  // namespace

struct KdTree::Impl {
  FinitePoints data;
  Index index;
  explicit Impl(FinitePoints d)
      : data(std::move(d)), index(3, data, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    index.buildIndex();
  }
};

KdTree::KdTree(std::span<const Eigen::Vector3f> points) {
  FinitePoints data{points, {}};
  data.ids.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].allFinite()) data.ids.push_back(static_cast<std::uint32_t>(i));
  }
  impl_ = std::make_unique<Impl>(std::move(data));
}

KdTree::~KdTree() = default;

std::size_t KdTree::size() const { return impl_->data.ids.size(); }

void KdTree::knn(const Eigen::Vector3f& query, std::size_t k, std::vector<Neighbor>& out) const {
  out.clear();
  k = std::min(k, size());
  if (k == 0) return;
  std::vector<std::uint32_t> ids(k);
  std::vector<float> dists(k);
  const std::size_t found = impl_->index.knnSearch(query.data(), k, ids.data(), dists.data());
  out.reserve(found);
  for (std::size_t i = 0; i < found; ++i) out.push_back({impl_->data.ids[ids[i]], dists[i]});
  std::sort(out.begin(), out.end(), [](const Neighbor& a, const Neighbor& b) {
    return a.squared_distance != b.squared_distance ? a.squared_distance < b.squared_distance
                                                    : a.index < b.index;
  });
}

}  // namespace cloudforge
