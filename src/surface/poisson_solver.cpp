// One depth of the screened Poisson system with trilinear elements, matrix-free: the stiffness
// and screening terms are applied cell by cell. Cells of one parity class share no corner, so
// each class is scattered in parallel without races and the classes in a fixed order: the same
// sums whatever the thread count.
#include "surface/poisson_solver.hpp"

#include <algorithm>
#include <cmath>

#include "cloudforge/core/parallel.hpp"

namespace cloudforge::surface::detail {
namespace {

constexpr std::size_t kGrain = 2048;

// Calls f(cell index) for every cell, class by class.
template <typename F>
void for_cells_by_parity(const std::array<std::vector<std::uint32_t>, 8>& classes, const F& f) {
  for (const auto& cells : classes) {
    parallel_for(cells.size(), kGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) f(cells[i]);
    });
  }
}

double dot(const std::vector<float>& a, const std::vector<float>& b) {
  return parallel_reduce(
      a.size(), 16384, 0.0,
      [&](std::size_t lo, std::size_t hi) {
        double s = 0;
        for (std::size_t i = lo; i < hi; ++i) s += double(a[i]) * double(b[i]);
        return s;
      },
      [](double x, double y) { return x + y; });
}

// int phi_b grad(phi_a) over the unit cell (scale by h^2 for a cell of side h).
struct GradientTable {
  std::array<std::array<Eigen::Vector3f, 8>, 8> g{};
  GradientTable() {
    for (int a = 0; a < 8; ++a) {
      for (int b = 0; b < 8; ++b) {
        for (int axis = 0; axis < 3; ++axis) {
          double v = ((a >> axis) & 1) ? 0.5 : -0.5;
          for (int other = 0; other < 3; ++other) {
            if (other == axis) continue;
            v *= ((a >> other) & 1) == ((b >> other) & 1) ? 1.0 / 3 : 1.0 / 6;
          }
          g[a][b][axis] = static_cast<float>(v);
        }
      }
    }
  }
};

struct System {
  const Level& level;
  float h = 0;
  // Per sample: its position in its cell (screening sums each sample's own weights, not the
  // cell's mean position: exact for cells holding several samples).
  std::vector<Eigen::Vector3f> sample_t;
  float screen_w = 0;  // screening weight per sample

  // y = A x on every corner (fixed ones zeroed).
  void apply(const std::vector<float>& x, std::vector<float>& y) const {
    std::fill(y.begin(), y.end(), 0.0f);
    for_cells_by_parity(level.by_parity, [&](std::uint32_t c) {
      const auto& k = level.cell_corners[c];
      std::array<float, 8> xl{};
      float sum = 0;
      for (int a = 0; a < 8; ++a) sum += xl[a] = x[k[a]];
      std::array<float, 8> yl{};
      for (int a = 0; a < 8; ++a) {
        yl[a] = h * (5.0f / 12 * xl[a] + (xl[a ^ 1] + xl[a ^ 2] + xl[a ^ 4]) / 12 - sum / 12);
      }
      const std::int32_t s = level.sample_of_cell[c];
      if (s >= 0) {
        for (std::uint32_t i = level.sample_begin[s]; i < level.sample_end[s]; ++i) {
          const auto w = trilinear_weights(sample_t[i]);
          float v = 0;
          for (int a = 0; a < 8; ++a) v += w[a] * xl[a];
          for (int a = 0; a < 8; ++a) yl[a] += screen_w * w[a] * v;
        }
      }
      for (int a = 0; a < 8; ++a) y[k[a]] += yl[a];
    });
    for (std::size_t i = 0; i < y.size(); ++i) {
      if (level.fixed[i]) y[i] = 0;
    }
  }

  std::vector<float> diagonal() const {
    std::vector<float> d(level.corners.size(), 0.0f);
    for_cells_by_parity(level.by_parity, [&](std::uint32_t c) {
      const auto& k = level.cell_corners[c];
      const std::int32_t s = level.sample_of_cell[c];
      for (int a = 0; a < 8; ++a) d[k[a]] += h / 3;
      if (s < 0) return;
      for (std::uint32_t i = level.sample_begin[s]; i < level.sample_end[s]; ++i) {
        const auto w = trilinear_weights(sample_t[i]);
        for (int a = 0; a < 8; ++a) d[k[a]] += screen_w * w[a] * w[a];
      }
    });
    return d;
  }
};

// The coarser function at each corner, from its first cell's parent: per axis the corner sits
// at 0, 1/2 or 1 of the parent (child offset + corner offset, in half cells).
void prolong(Level& level, const Level& coarser) {
  parallel_for(level.corners.size(), kGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const std::uint32_t cell = level.corner_owner[i] / 8, k = level.corner_owner[i] % 8;
      const auto child = static_cast<std::uint32_t>(level.cells[cell] & 7);
      const auto& parent = coarser.cell_corners[level.parent[cell]];
      float v = 0;
      for (std::uint32_t m = 0; m < 8; ++m) {
        float w = 1;
        for (int axis = 0; axis < 3; ++axis) {
          const std::uint32_t half = ((child >> axis) & 1) + ((k >> axis) & 1);  // 0, 1 or 2
          const std::uint32_t up = (m >> axis) & 1;
          w *= half == 1 ? 0.5f : (half == 2) == (up == 1) ? 1.0f : 0.0f;
        }
        if (w != 0) v += w * coarser.solution[parent[m]];
      }
      level.solution[i] = v;
    }
  });
}

// Right-hand side int V . grad(phi_i) with V the samples' normals splatted trilinearly, each
// carrying `area` (so chi steps by about 1 across the surface); also the screening data.
std::vector<float> right_hand_side(System& sys, const Samples& samples, double area) {
  const Level& level = sys.level;
  const auto scale = static_cast<float>(std::ldexp(1.0, level.depth));
  std::vector<Eigen::Vector3f> field(level.corners.size(), Eigen::Vector3f::Zero());
  sys.sample_t.assign(samples.position.size(), Eigen::Vector3f::Zero());
  const auto coefficient = static_cast<float>(area / std::pow(double(sys.h), 3));
  for (const auto& group : level.samples_by_parity) {
    parallel_for(group.size(), 256, [&](std::size_t b, std::size_t e) {
      for (std::size_t g = b; g < e; ++g) {
        const std::uint32_t s = group[g];
        const std::uint32_t cell = level.sample_cells[s];
        const auto c = morton_decode(level.cells[cell]);
        const Eigen::Vector3f origin(static_cast<float>(c[0]), static_cast<float>(c[1]),
                                     static_cast<float>(c[2]));
        std::array<Eigen::Vector3f, 8> local{};
        for (auto& v : local) v.setZero();
        for (std::uint32_t i = level.sample_begin[s]; i < level.sample_end[s]; ++i) {
          const Eigen::Vector3f t =
              (samples.position[i] * scale - origin).cwiseMax(0.0f).cwiseMin(1.0f);
          const auto w = trilinear_weights(t);
          for (int k = 0; k < 8; ++k) local[k] += w[k] * samples.normal[i];
          sys.sample_t[i] = t;
        }
        for (int k = 0; k < 8; ++k) field[level.cell_corners[cell][k]] += coefficient * local[k];
      }
    });
  }
  static const GradientTable table;
  const float h2 = sys.h * sys.h;
  std::vector<float> rhs(level.corners.size(), 0.0f);
  for_cells_by_parity(level.by_parity, [&](std::uint32_t c) {
    const auto& k = level.cell_corners[c];
    std::array<float, 8> bl{};
    bool any = false;
    for (int b = 0; b < 8; ++b) {
      const Eigen::Vector3f& v = field[k[b]];
      if (v.isZero()) continue;
      any = true;
      for (int a = 0; a < 8; ++a) bl[a] += h2 * table.g[a][b].dot(v);
    }
    if (!any) return;
    for (int a = 0; a < 8; ++a) rhs[k[a]] += bl[a];
  });
  return rhs;
}

}  // namespace

SolveReport solve_level(Level& level, const Level* coarser, const Samples& samples,
                        const SolveSettings& settings) {
  System sys{level, static_cast<float>(std::ldexp(1.0, -level.depth)), {}, 0};
  level.solution.assign(level.corners.size(), 0.0f);
  if (coarser) prolong(level, *coarser);
  std::vector<float> b = right_hand_side(sys, samples, settings.sample_area);
  // Screening alpha 2^d area per sample: the same share of the stiffness at every depth.
  sys.screen_w =
      static_cast<float>(settings.screening * std::ldexp(1.0, level.depth) * settings.sample_area);

  const std::size_t n = level.corners.size();
  std::vector<float> r(n), z(n), p(n), q(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (level.fixed[i]) b[i] = 0;
  }
  const double b_norm = std::sqrt(dot(b, b));
  SolveReport report;
  if (b_norm == 0) return report;
  sys.apply(level.solution, q);
  const std::vector<float> diag = sys.diagonal();
  std::vector<float> inv(n);
  for (std::size_t i = 0; i < n; ++i) {
    r[i] = b[i] - q[i];
    inv[i] = level.fixed[i] || diag[i] <= 0 ? 0.0f : 1.0f / diag[i];
    z[i] = inv[i] * r[i];
    p[i] = z[i];
  }
  double rz = dot(r, z);
  double r_norm = std::sqrt(dot(r, r));
  while (report.iterations < settings.max_iterations && r_norm > settings.tolerance * b_norm) {
    sys.apply(p, q);
    const double pq = dot(p, q);
    if (!(pq > 0)) break;
    const auto alpha = static_cast<float>(rz / pq);
    parallel_for(n, 16384, [&](std::size_t lo, std::size_t hi) {
      for (std::size_t i = lo; i < hi; ++i) {
        level.solution[i] += alpha * p[i];
        r[i] -= alpha * q[i];
        z[i] = inv[i] * r[i];
      }
    });
    const double rz_next = dot(r, z);
    const auto beta = static_cast<float>(rz_next / rz);
    rz = rz_next;
    parallel_for(n, 16384, [&](std::size_t lo, std::size_t hi) {
      for (std::size_t i = lo; i < hi; ++i) p[i] = z[i] + beta * p[i];
    });
    r_norm = std::sqrt(dot(r, r));
    ++report.iterations;
  }
  report.residual = r_norm / b_norm;
  return report;
}

float evaluate_corner(const std::vector<Level>& levels, int finest,
                      const std::array<std::uint32_t, 3>& corner) {
  for (auto it = levels.rbegin(); it != levels.rend(); ++it) {
    const Level& level = *it;
    const int shift = finest - level.depth;
    const std::uint32_t last = (1U << level.depth) - 1;
    std::array<std::uint32_t, 3> cell{};
    Eigen::Vector3f t;
    for (int a = 0; a < 3; ++a) {
      cell[a] = std::min(corner[a] >> shift, last);
      t[a] = static_cast<float>(corner[a] - (cell[a] << shift)) / static_cast<float>(1U << shift);
    }
    const std::uint32_t c = level.cell_index.find(morton_encode(cell[0], cell[1], cell[2]));
    if (c == CodeMap::kMissing) continue;
    const auto w = trilinear_weights(t);
    float v = 0;
    for (int k = 0; k < 8; ++k) v += w[k] * level.solution[level.cell_corners[c][k]];
    return v;
  }
  return 0;  // unreachable: the first level keeps every cell
}

float evaluate_point(const std::vector<Level>& levels, const Eigen::Vector3f& p) {
  for (auto it = levels.rbegin(); it != levels.rend(); ++it) {
    if (level_has(*it, p)) return interpolate(*it, it->solution, p);
  }
  return 0;  // unreachable: the first level keeps every cell
}

std::vector<float> splat_counts(const Level& level, const Samples& samples) {
  std::vector<float> counts(level.corners.size(), 0.0f);
  const auto scale = static_cast<float>(std::ldexp(1.0, level.depth));
  for (std::size_t s = 0; s < level.sample_cells.size(); ++s) {
    const std::uint32_t cell = level.sample_cells[s];
    const auto c = morton_decode(level.cells[cell]);
    const Eigen::Vector3f origin(static_cast<float>(c[0]), static_cast<float>(c[1]),
                                 static_cast<float>(c[2]));
    for (std::uint32_t i = level.sample_begin[s]; i < level.sample_end[s]; ++i) {
      const auto w =
          trilinear_weights((samples.position[i] * scale - origin).cwiseMax(0.0f).cwiseMin(1.0f));
      for (int k = 0; k < 8; ++k) counts[level.cell_corners[cell][k]] += w[k];
    }
  }
  return counts;
}

namespace {

// The level's cell holding p and p's position in it.
std::uint32_t locate(const Level& level, const Eigen::Vector3f& p, Eigen::Vector3f& t) {
  const auto n = static_cast<float>(1U << level.depth);
  std::array<std::uint32_t, 3> cell{};
  for (int a = 0; a < 3; ++a) {
    const float u = std::clamp(p[a] * n, 0.0f, n - 0.5f);
    cell[a] = static_cast<std::uint32_t>(u);
    t[a] = std::clamp(p[a] * n - static_cast<float>(cell[a]), 0.0f, 1.0f);
  }
  return level.cell_index.find(morton_encode(cell[0], cell[1], cell[2]));
}

}  // namespace

bool level_has(const Level& level, const Eigen::Vector3f& p) {
  Eigen::Vector3f t;
  return locate(level, p, t) != CodeMap::kMissing;
}

float interpolate(const Level& level, const std::vector<float>& values, const Eigen::Vector3f& p) {
  Eigen::Vector3f t;
  const std::uint32_t c = locate(level, p, t);
  if (c == CodeMap::kMissing) return 0;
  const auto w = trilinear_weights(t);
  float v = 0;
  for (int k = 0; k < 8; ++k) v += w[k] * values[level.cell_corners[c][k]];
  return v;
}

}  // namespace cloudforge::surface::detail
