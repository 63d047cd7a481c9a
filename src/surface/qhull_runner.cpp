#include "surface/qhull_runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <utility>

#include "cloudforge/core/error.hpp"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace cloudforge::surface::detail {
namespace {

// Qhull's messages, captured: a memory stream (or /dev/null where there is none).
class MessageSink {
 public:
  MessageSink() {
    file_ = open_memstream(&buffer_, &size_);
    if (!file_) file_ = std::fopen("/dev/null", "w");
    if (!file_) throw Error("Qhull: could not open a stream for its messages");
  }
  ~MessageSink() {
    std::fclose(file_);
    std::free(buffer_);
  }
  MessageSink(const MessageSink&) = delete;
  MessageSink& operator=(const MessageSink&) = delete;
  FILE* file() const { return file_; }
  // The first line naming a Qhull error ("QH6154 Qhull precision error: ..."), or the first line.
  std::string first_error() {
    std::fflush(file_);
    if (!buffer_) return {};
    const std::string all(buffer_, size_);
    std::size_t at = all.find("error");
    at = at == std::string::npos ? 0 : all.rfind('\n', at);
    at = at == std::string::npos ? 0 : at + 1;
    std::string line = all.substr(at, all.find('\n', at) - at);
    while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.pop_back();
    return line;
  }

 private:
  FILE* file_ = nullptr;
  char* buffer_ = nullptr;
  std::size_t size_ = 0;
};

// One Qhull run; its memory is freed when this goes out of scope, thrown out of or not.
class QhullRun {
 public:
  QhullRun(std::span<const double> coords, int dim, const char* command, const std::string& option,
           const char* needs)
      : coords_(coords), qh_(std::make_unique<qhT>()) {
    // Qhull reports identical points as an internal error; say what it is.
    if (std::all_of(coords_.begin(), coords_.end(), [&](double c) { return c == coords_[0]; })) {
      throw InvalidArgument(option,
                            std::string("spans no ") + needs + ": all the points are at one place");
    }
    qh_zero(qh_.get(), sink_.file());
    std::string cmd = command;
    const int points = static_cast<int>(coords_.size() / static_cast<std::size_t>(dim));
    // Read only (ismalloc False, no scaling or joggling option), whatever the signature says.
    auto* data = const_cast<coordT*>(coords_.data());
    const int code =
        qh_new_qhull(qh_.get(), dim, points, data, False, cmd.data(), nullptr, sink_.file());
    started_ = true;
    if (code == qh_ERRnone) return;
    const std::string detail = sink_.first_error();
    const std::string qhull = detail.empty() ? "" : " (Qhull: " + detail + ")";
    if (code == qh_ERRsingular || code == qh_ERRprec || code == qh_ERRinput) {
      throw InvalidArgument(option, std::string("spans no ") + needs +
                                        ": the points are flat, collinear or coincident" + qhull);
    }
    throw InvalidArgument(option, "Qhull failed with code " + std::to_string(code) + qhull);
  }
  ~QhullRun() {
    if (!started_) return;
    qh_freeqhull(qh_.get(), !qh_ALL);
    int long_left = 0, long_total = 0;
    qh_memfreeshort(qh_.get(), &long_left, &long_total);
  }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;
  qhT* qh() const { return qh_.get(); }
  const double* point(std::uint32_t i, int dim) const { return coords_.data() + i * dim; }

 private:
  std::span<const double> coords_;
  MessageSink sink_;
  std::unique_ptr<qhT> qh_;
  bool started_ = false;
};

// The facet's vertices as point indices, in Qhull's (deterministic) order.
template <std::size_t N>
bool facet_points(qhT* qh, facetT* facet, std::array<std::uint32_t, N>& out) {
  if (qh_setsize(qh, facet->vertices) != static_cast<int>(N)) return false;
  std::size_t k = 0;
  vertexT *vertex, **vertexp;
  FOREACHvertex_(facet->vertices) {
    out[k++] = static_cast<std::uint32_t>(qh_pointid(qh, vertex->point));
  }
  return true;
}

}  // namespace

std::vector<std::array<std::uint32_t, 3>> qhull_convex_hull_3d(std::span<const double> xyz,
                                                               const std::string& option) {
  QhullRun run(xyz, 3, "qhull Qt", option, "volume");
  qhT* qh = run.qh();
  std::vector<std::array<std::uint32_t, 3>> out;
  facetT* facet;
  FORALLfacets {
    std::array<std::uint32_t, 3> t;
    if (!facet_points(qh, facet, t)) continue;
    const double *a = run.point(t[0], 3), *b = run.point(t[1], 3), *c = run.point(t[2], 3);
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                         u[0] * v[1] - u[1] * v[0]};
    // Qhull's normal points outward; the winding follows it.
    if (n[0] * facet->normal[0] + n[1] * facet->normal[1] + n[2] * facet->normal[2] < 0) {
      std::swap(t[1], t[2]);
    }
    out.push_back(t);
  }
  return out;
}

std::vector<std::uint32_t> qhull_convex_hull_2d(std::span<const double> xy,
                                                const std::string& option) {
  QhullRun run(xy, 2, "qhull", option, "area");
  qhT* qh = run.qh();
  std::vector<std::uint32_t> ids;
  double cx = 0, cy = 0;
  vertexT* vertex;
  FORALLvertices {
    const auto id = static_cast<std::uint32_t>(qh_pointid(qh, vertex->point));
    ids.push_back(id);
    cx += run.point(id, 2)[0];
    cy += run.point(id, 2)[1];
  }
  cx /= static_cast<double>(ids.size());
  cy /= static_cast<double>(ids.size());
  // A convex polygon's vertices sorted by angle about their centroid are counter-clockwise.
  std::vector<std::pair<double, std::uint32_t>> by_angle;
  for (const std::uint32_t id : ids) {
    by_angle.emplace_back(std::atan2(run.point(id, 2)[1] - cy, run.point(id, 2)[0] - cx), id);
  }
  std::sort(by_angle.begin(), by_angle.end());
  ids.clear();
  for (const auto& [angle, id] : by_angle) ids.push_back(id);
  return ids;
}

std::vector<std::uint32_t> qhull_delaunay(std::span<const double> coords, int dim,
                                          const std::string& option) {
  QhullRun run(coords, dim, "qhull d Qt Qbb Qc Qz", option, dim == 2 ? "area" : "volume");
  qhT* qh = run.qh();
  const auto points = static_cast<std::uint32_t>(coords.size() / static_cast<std::size_t>(dim));
  std::vector<std::uint32_t> out;
  // Qz's point at infinity (index `points`) is only on upper facets; checked all the same.
  const auto finite = [&](const auto& t) {
    return std::all_of(t.begin(), t.end(), [&](std::uint32_t i) { return i < points; });
  };
  facetT* facet;
  FORALLfacets {
    if (facet->upperdelaunay) continue;
    if (dim == 2) {
      std::array<std::uint32_t, 3> t;
      if (facet_points(qh, facet, t) && finite(t)) out.insert(out.end(), t.begin(), t.end());
    } else {
      std::array<std::uint32_t, 4> t;
      if (facet_points(qh, facet, t) && finite(t)) out.insert(out.end(), t.begin(), t.end());
    }
  }
  return out;
}

}  // namespace cloudforge::surface::detail
