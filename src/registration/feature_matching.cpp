#include "cloudforge/registration/feature_matching.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>

#include <nanoflann.hpp>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"

namespace cloudforge {
namespace {

// Relative slack under which two descriptor distances count as tied (nanoflann sums in another
// order, so its distances may differ from ours in the last bits).
constexpr float kTieSlack = 1e-5f;

// nanoflann's dataset interface over the finite descriptors, addressed through an index table.
struct Descriptors {
  const FeatureHistograms* h = nullptr;
  std::vector<std::uint32_t> ids;  // point index of each indexed descriptor

  std::size_t kdtree_get_point_count() const { return ids.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const {
    return h->values[ids[i] * h->bins + dim];
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Index = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Adaptor<float, Descriptors, float, std::uint32_t>, Descriptors, -1,
    std::uint32_t>;

bool finite_row(std::span<const float> row) {
  return std::all_of(row.begin(), row.end(), [](float v) { return std::isfinite(v); });
}

// Our own distance, summed in one fixed order, so ties and results never depend on nanoflann.
float distance2(std::span<const float> a, std::span<const float> b) {
  float sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return sum;
}

class DescriptorTree {
 public:
  explicit DescriptorTree(const FeatureHistograms& h) : data_{&h, {}} {
    const std::size_t n = h.bins == 0 ? 0 : h.values.size() / h.bins;
    for (std::size_t i = 0; i < n; ++i) {
      if (finite_row(h.of(i))) data_.ids.push_back(static_cast<std::uint32_t>(i));
    }
    index_ = std::make_unique<Index>(static_cast<int>(h.bins), data_,
                                     nanoflann::KDTreeSingleIndexAdaptorParams(16));
    index_->buildIndex();
  }
  bool empty() const { return data_.ids.empty(); }

  // The indexed point nearest to `q` (ties: lowest point index).
  std::uint32_t nearest(std::span<const float> q) const {
    const std::size_t want = std::min<std::size_t>(2, data_.ids.size());
    std::uint32_t ids[2];
    float dists[2];
    const std::size_t found = index_->knnSearch(q.data(), want, ids, dists);
    std::pair<float, std::uint32_t> best{INFINITY, 0}, second{INFINITY, 0};
    for (std::size_t i = 0; i < found; ++i) {
      const std::uint32_t id = data_.ids[ids[i]];
      const std::pair<float, std::uint32_t> c{distance2(q, data_.h->of(id)), id};
      if (c < best) {
        second = best;
        best = c;
      } else if (c < second) {
        second = c;
      }
    }
    if (found < 2 || second.first > best.first * (1 + kTieSlack)) return best.second;
    // A tie (duplicate descriptors): every candidate at that distance, the lowest index wins.
    thread_local std::vector<std::pair<std::uint32_t, float>> matches;
    matches.clear();
    nanoflann::SearchParams params;
    params.sorted = false;
    index_->radiusSearch(q.data(), best.first * (1 + 4 * kTieSlack) + 1e-30f, matches, params);
    for (const auto& m : matches) {
      const std::uint32_t id = data_.ids[m.first];
      best = std::min(best, std::pair<float, std::uint32_t>{distance2(q, data_.h->of(id)), id});
    }
    return best.second;
  }

 private:
  Descriptors data_;
  std::unique_ptr<Index> index_;
};

void check_histograms(const FeatureHistograms& source, const FeatureHistograms& target) {
  for (const auto* h : {&source, &target}) {
    const std::string which = h == &source ? "source_features" : "target_features";
    if (h->bins == 0) throw InvalidArgument(which, "has no bins");
    if (h->values.size() % h->bins != 0) {
      throw InvalidArgument(which, "holds a partial histogram (values not a multiple of bins)");
    }
  }
  if (source.bins != target.bins) {
    throw InvalidArgument(
        "target_features",
        "has " + std::to_string(target.bins) + " bins, the source " + std::to_string(source.bins));
  }
}

}  // namespace

std::vector<FeatureCorrespondence> match_features(const FeatureHistograms& source,
                                                  const FeatureHistograms& target,
                                                  const FeatureMatchOptions& options) {
  check_histograms(source, target);
  const DescriptorTree target_tree(target);
  const std::size_t n = source.values.size() / source.bins;
  if (target_tree.empty() || n == 0) return {};
  constexpr std::uint32_t kNone = ~std::uint32_t{0};
  std::vector<std::uint32_t> forward(n, kNone);
  parallel_for(n, 64, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      if (finite_row(source.of(i))) forward[i] = target_tree.nearest(source.of(i));
    }
  });
  std::vector<FeatureCorrespondence> out;
  for (std::size_t i = 0; i < n; ++i) {
    if (forward[i] != kNone) out.push_back({static_cast<std::uint32_t>(i), forward[i]});
  }
  if (!options.mutual) return out;
  // Reciprocity: look back from each matched target point into the source.
  const DescriptorTree source_tree(source);
  std::vector<char> keep(out.size(), 0);
  parallel_for(out.size(), 64, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      keep[k] = source_tree.nearest(target.of(out[k].target)) == out[k].source ? 1 : 0;
    }
  });
  std::vector<FeatureCorrespondence> mutual;
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (keep[k]) mutual.push_back(out[k]);
  }
  return mutual;
}

}  // namespace cloudforge
