#include "cloudforge/search/kdtree.hpp"

#include "search/batch_neighbors.hpp"
#include "search/distinct_positions.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nanoflann.hpp>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"

namespace cloudforge {
namespace {

// nanoflann's dataset interface over the distinct finite positions, each addressed by its
// smallest id.
struct FinitePoints {
  std::span<const Eigen::Vector3f> points;
  search::detail::DistinctPositions positions;

  std::size_t kdtree_get_point_count() const { return positions.size(); }
  float kdtree_get_pt(std::size_t u, std::size_t dim) const {
    return points[positions.first[u]][dim];
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Index = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<float, FinitePoints, float, std::uint32_t>, FinitePoints, 3,
    std::uint32_t>;

bool nearer(const Neighbor& a, const Neighbor& b) {
  return a.squared_distance != b.squared_distance ? a.squared_distance < b.squared_distance
                                                  : a.index < b.index;
}

}  // namespace

struct KdTree::Impl {
  FinitePoints data;
  Index index;
  explicit Impl(FinitePoints d)
      : data(std::move(d)), index(3, data, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    index.buildIndex();
  }

  // Our own distance to nanoflann's position u (nanoflann may round differently); `index` is
  // the position number until expanded.
  Neighbor exact(const Eigen::Vector3f& q, std::uint32_t u) const {
    return {u, squared_distance(data.points[data.positions.first[u]], q)};
  }

  // Appends up to `limit` smallest ids of each position in [b, e) with its distance.
  void expand(const Neighbor* b, const Neighbor* e, std::size_t limit,
              std::vector<Neighbor>& out) const {
    const auto& pos = data.positions;
    for (const Neighbor* c = b; c < e; ++c) {
      const std::uint32_t from = pos.begin[c->index];
      const std::size_t count = std::min<std::size_t>(pos.copies(c->index), limit);
      for (std::size_t i = from; i < from + count; ++i) {
        out.push_back({pos.ids[i], c->squared_distance});
      }
    }
  }

  // The k nearest; with a bound, only those nearer than it (the search prunes by it from the
  // start, so a query far from every point costs little). Searches positions: the nearest ones
  // up to k points, with every position tied at the last one's distance; then only the k
  // smallest ids of each can be among the k nearest points.
  void knn(const Eigen::Vector3f& q, std::size_t k, std::vector<Neighbor>& out,
           float squared_bound = std::numeric_limits<float>::max()) const {
    // One extra candidate reveals ties at the k-th distance, which are then resolved by index.
    const std::size_t want = std::min(k + 1, data.positions.size());
    // Scratch kept per thread: batch searches call this millions of times.
    thread_local std::vector<std::uint32_t> ids;
    thread_local std::vector<float> dists;
    thread_local std::vector<Neighbor> found;
    ids.resize(want);
    dists.resize(want);
    nanoflann::KNNResultSet<float, std::uint32_t, std::size_t> result(want);
    result.init(ids.data(), dists.data());
    dists[want - 1] = squared_bound;  // the result set's worst distance: prunes the search
    index.findNeighbors(result, q.data(), nanoflann::SearchParams());
    // Without copies a position is a point: the candidates go straight to `out`.
    const bool copies = data.positions.has_copies();
    std::vector<Neighbor>& cand = copies ? found : out;
    cand.clear();
    for (std::size_t i = 0; i < result.size(); ++i) cand.push_back(exact(q, ids[i]));
    // Positions are numbered in order of their smallest id: (distance, number) order is
    // (distance, smallest id) order.
    std::sort(cand.begin(), cand.end(), nearer);
    // The first position at which the points so far number k.
    std::size_t last = std::min(k - 1, cand.size());
    if (copies) {
      last = cand.size();
      for (std::size_t i = 0, points = 0; i < cand.size() && last == cand.size(); ++i) {
        points += data.positions.copies(cand[i].index);
        if (points >= k) last = i;
      }
    }
    if (last + 1 < cand.size()) {
      const float d = cand[last].squared_distance;
      if (cand[last + 1].squared_distance <= d * (1 + kSlack)) {
        cand.clear();
        within_positions(q, d, cand);
      } else {
        cand.resize(last + 1);
      }
    }
    if (copies) {
      expand(cand.data(), cand.data() + cand.size(), k, out);
      std::sort(out.begin(), out.end(), nearer);
    } else {
      for (Neighbor& n : out) n.index = data.positions.first[n.index];
    }
    if (out.size() > k) out.resize(k);
  }

  // The positions within the radius (by our distance), sorted by distance then smallest id.
  void within_positions(const Eigen::Vector3f& q, float squared_radius, std::vector<Neighbor>& out,
                        bool sorted = true) const {
    thread_local std::vector<std::pair<std::uint32_t, float>> matches;
    matches.clear();
    nanoflann::SearchParams params;
    params.sorted = false;
    // Search a hair wider, then filter by our own distance, so rounding never drops a point.
    index.radiusSearch(q.data(), squared_radius * (1 + kSlack) + 1e-30f, matches, params);
    for (const auto& m : matches) {
      const Neighbor n = exact(q, m.first);
      if (n.squared_distance <= squared_radius) out.push_back(n);
    }
    if (sorted) std::sort(out.begin(), out.end(), nearer);
  }

  void within(const Eigen::Vector3f& q, float squared_radius, std::vector<Neighbor>& out,
              bool sorted = true) const {
    if (!data.positions.has_copies()) {
      within_positions(q, squared_radius, out, sorted);
      for (Neighbor& n : out) n.index = data.positions.first[n.index];
      return;
    }
    thread_local std::vector<Neighbor> found;
    found.clear();
    within_positions(q, squared_radius, found, sorted);
    // Every id is part of the answer; the expansion is sorted unless positions tie.
    expand(found.data(), found.data() + found.size(), std::numeric_limits<std::size_t>::max(), out);
    if (sorted) std::sort(out.begin(), out.end(), nearer);
  }

  static constexpr float kSlack = 1e-5f;  // relative; far above float rounding of a distance
};

KdTree::KdTree(std::span<const Eigen::Vector3f> points) {
  FinitePoints data{points, search::detail::group_positions(points)};
  impl_ = std::make_unique<Impl>(std::move(data));
}

KdTree::~KdTree() = default;

std::size_t KdTree::size() const {
  return impl_->data.positions.ids.size();
}

void KdTree::search(const Eigen::Vector3f& query, const Neighborhood& hood,
                    std::vector<Neighbor>& out) const {
  hood.validate();
  out.clear();
  if (size() == 0 || !query.allFinite()) return;
  if (hood.radius == 0) {
    impl_->knn(query, hood.k, out);
    return;
  }
  const float r2 = hood.radius * hood.radius;
  if (hood.k == 0) {
    impl_->within(query, r2, out);
    return;
  }
  impl_->knn(query, hood.k, out, r2 * (1 + Impl::kSlack) + 1e-30f);
  while (!out.empty() && out.back().squared_distance > r2) out.pop_back();
}

void KdTree::within_unsorted(const Eigen::Vector3f& query, float radius,
                             std::vector<Neighbor>& out) const {
  out.clear();
  if (!(radius > 0) || !std::isfinite(radius)) {
    throw InvalidArgument("radius", "must be finite and > 0");
  }
  if (size() == 0 || !query.allFinite()) return;
  impl_->within(query, radius * radius, out, false);
}

NeighborLists KdTree::search_all(std::span<const Eigen::Vector3f> queries,
                                 const Neighborhood& hood) const {
  hood.validate();
  return search::detail::batch_neighbors(
      queries.size(), 2048,
      [&](std::size_t q, std::vector<Neighbor>& found) { search(queries[q], hood, found); });
}

}  // namespace cloudforge
