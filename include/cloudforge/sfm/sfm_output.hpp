#pragma once
// What `cloudforge sfm` leaves in its output folder: the largest model as COLMAP's text model
// (cameras.txt, images.txt, points3D.txt) with its points as points.ply, the other models under
// models/N/ alike, and report.json (per image: camera, focal source, features; per model: counts
// and errors; unregistered images with the reason; notes; seconds per step).
#include <string>

#include <nlohmann/json.hpp>

#include "cloudforge/sfm/sfm_pipeline.hpp"

namespace cloudforge {

nlohmann::json sfm_report_json(const SfmRunResult& result);

// Writes every file atomically into `folder`, created when missing (its parent must exist).
// Throws IoError naming the file that could not be written.
void write_sfm_outputs(const std::string& folder, const SfmRunResult& result);

}  // namespace cloudforge
