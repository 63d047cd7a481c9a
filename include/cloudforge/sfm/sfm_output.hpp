#pragma once
// What `cloudforge sfm` leaves in its output folder: the largest model as COLMAP's text model
// (cameras.txt, images.txt, points3D.txt) with its points as points.ply and its cameras as
// frustums in cameras.ply (a mesh the viewer shows beside the points), the other models under
// models/N/ alike, and report.json (per image: camera, focal source, features; per model: counts
// and errors; unregistered images with the reason; notes; seconds per step).
#include <string>

#include <nlohmann/json.hpp>

#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/sfm/sfm_pipeline.hpp"

namespace cloudforge {

nlohmann::json sfm_report_json(const SfmRunResult& result);

// Each registered image as a pyramid (apex at the camera centre, base the image rectangle at a
// depth of `depth`, or a tenth of the median camera-to-point distance when 0), coloured from red
// (first image) to blue (last), so that the viewer shows where the photographs were taken.
TriangleMesh camera_frustums(const SfmReconstruction& model, double depth = 0);

// Writes every file atomically into `folder`, created when missing (its parent must exist).
// Throws IoError naming the file that could not be written.
void write_sfm_outputs(const std::string& folder, const SfmRunResult& result);

}  // namespace cloudforge
