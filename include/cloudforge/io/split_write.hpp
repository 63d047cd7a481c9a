#pragma once
// One file per label of an integer field (the objects of a segmented scene): `objects.pcd` with
// cluster_id 0, 1, 2 becomes objects_0.pcd, objects_1.pcd, objects_2.pcd.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/io/io.hpp"

namespace cloudforge {

// `path`'s stem + "_" + label + its extension, in its folder.
std::string split_file_name(const std::string& path, std::int64_t label);

struct SplitWriteResult {
  std::vector<std::int64_t> labels;  // ascending
  std::vector<std::string> files;    // one per label, split_file_name(path, label)
  // Files named like parts of this split (STEM_N.EXT beside `path`) whose label N was not
  // written this time: left from an earlier run with more labels. Reported, never deleted.
  std::vector<std::string> stale;
};

// Writes the points of each label >= 0 of `field` (an integer field of one component; negative
// labels are noise or unlabelled and are not written) to split_file_name(path, label), each file
// atomically with write_point_cloud. If one write fails, the files already written are removed
// before the error is rethrown, so a failed split leaves none of its files. Throws
// InvalidArgument naming `field` when the cloud has no such integer field.
SplitWriteResult write_point_cloud_split(const std::string& path, const PointCloud& cloud,
                                         std::string_view field, const WriteOptions& options = {});

}  // namespace cloudforge
