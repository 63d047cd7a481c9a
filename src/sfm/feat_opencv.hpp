#pragma once
// OpenCV for image loading, SIFT and retrieval (private to src/sfm): its headers read as system
// headers, since they do not pass our -Wconversion -Werror.
#pragma GCC system_header
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
