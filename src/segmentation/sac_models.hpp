#pragma once
// Private to segmentation/: the sample consensus models behind one interface (minimal solver,
// distances, least-squares refit, constraints) over the engine's struct-of-arrays point set.
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/segmentation/sample_consensus.hpp"

namespace cloudforge::segmentation::detail {

// Up to 7 coefficients, laid out as SacModel documents (unused tail entries are 0).
using Coefficients = std::array<double, 7>;

// The finite points the engine works on, as separate float arrays so distance loops vectorise.
struct SacPoints {
  std::vector<float> x, y, z;
  std::vector<float> nx, ny, nz;      // empty when normals are not used
  std::vector<std::size_t> original;  // index of each point in the cloud
  std::size_t size() const { return x.size(); }
  bool has_normals() const { return !nx.empty(); }
  Eigen::Vector3d point(std::size_t i) const { return {x[i], y[i], z[i]}; }
  Eigen::Vector3d normal(std::size_t i) const { return {nx[i], ny[i], nz[i]}; }
};

// What the models need from the options, checked and converted once.
struct ModelSpec {
  SacModel type = SacModel::Plane;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit
  double max_axis_angle = 0;                        // radians
  double normal_weight = 0;                         // 0 when normals are not used
  double min_radius = 0, max_radius = 0;            // metres
  double min_half_angle = 0, max_half_angle = 0;    // radians
};

std::size_t sample_size(SacModel model);
std::size_t coefficient_count(SacModel model);
bool needs_normals(SacModel model);

// The model through a minimal sample, or nothing when the sample is degenerate or the model
// breaks the spec's constraints.
std::optional<Coefficients> fit_sample(const ModelSpec& spec, const SacPoints& points,
                                       std::span<const std::size_t> sample);

// Least-squares model of the members (at least sample_size of them), started from `start`; nothing
// when the fit is degenerate or breaks the constraints.
std::optional<Coefficients> fit_least_squares(const ModelSpec& spec, const SacPoints& points,
                                              std::span<const std::size_t> members,
                                              const Coefficients& start);

// out[i - begin] = distance of point i to the model (blended with the normal angle when the spec
// has a normal weight), for i in [begin, end). NaN never compares <= a threshold.
void distances(const ModelSpec& spec, const Coefficients& model, const SacPoints& points,
               std::size_t begin, std::size_t end, float* out);

// Constraint checks shared by the solvers and the refits.
bool radius_allowed(const ModelSpec& spec, double radius);
bool plane_normal_allowed(const ModelSpec& spec, const Eigen::Vector3d& normal);

// The families behind the three dispatchers above: planes and lines (sac_models_planar.cpp),
// circles and spheres (sac_models_round.cpp), cylinders and cones (sac_models_axial.cpp).
std::optional<Coefficients> fit_sample_planar(const ModelSpec& spec, const SacPoints& points,
                                              std::span<const std::size_t> sample);
std::optional<Coefficients> fit_sample_round(const ModelSpec& spec, const SacPoints& points,
                                             std::span<const std::size_t> sample);
std::optional<Coefficients> fit_sample_axial(const ModelSpec& spec, const SacPoints& points,
                                             std::span<const std::size_t> sample);
std::optional<Coefficients> refit_planar(const ModelSpec& spec, const SacPoints& points,
                                         std::span<const std::size_t> members,
                                         const Coefficients& start);
std::optional<Coefficients> refit_round(const ModelSpec& spec, const SacPoints& points,
                                        std::span<const std::size_t> members,
                                        const Coefficients& start);
std::optional<Coefficients> refit_axial(const ModelSpec& spec, const SacPoints& points,
                                        std::span<const std::size_t> members,
                                        const Coefficients& start);
void distances_planar(const ModelSpec& spec, const Coefficients& model, const SacPoints& points,
                      std::size_t begin, std::size_t end, float* out);
void distances_round(const ModelSpec& spec, const Coefficients& model, const SacPoints& points,
                     std::size_t begin, std::size_t end, float* out);
void distances_axial(const ModelSpec& spec, const Coefficients& model, const SacPoints& points,
                     std::size_t begin, std::size_t end, float* out);

// Blends a Euclidean distance with the angle (radians) between a point normal and the model's
// unit normal direction there, both signs of the normal alike (PCL's SACMODEL_NORMAL_*).
inline float blend_normal(float distance, float w, float nx, float ny, float nz, float mx, float my,
                          float mz) {
  float c = std::abs(nx * mx + ny * my + nz * mz);
  c = c > 1.0f ? 1.0f : c;
  return w * std::acos(c) + (1.0f - w) * distance;
}

}  // namespace cloudforge::segmentation::detail
