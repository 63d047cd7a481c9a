# The OpenCV 4.6 modules cloudforge uses (SIFT in features2d, the seeded USAC estimators in
# calib3d), from Debian's per-module packages (libopencv-{core,imgproc,features2d,calib3d}-dev).
# Those ship no OpenCVConfig.cmake (only the libopencv-dev meta package, which pulls every
# module with its GUI and video stacks), so the headers and libraries are found here and given
# as one imported target, OpenCVModules::OpenCVModules.
find_path(OpenCVModules_INCLUDE_DIR opencv2/features2d.hpp PATH_SUFFIXES opencv4)
set(_cloudforge_opencv_libraries)
foreach(_module core imgproc features2d calib3d flann)
  find_library(OpenCVModules_${_module}_LIBRARY opencv_${_module})
  list(APPEND _cloudforge_opencv_libraries OpenCVModules_${_module}_LIBRARY)
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCVModules
  REQUIRED_VARS OpenCVModules_INCLUDE_DIR ${_cloudforge_opencv_libraries})
if(OpenCVModules_FOUND AND NOT TARGET OpenCVModules::OpenCVModules)
  add_library(OpenCVModules::OpenCVModules INTERFACE IMPORTED)
  set_target_properties(OpenCVModules::OpenCVModules PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${OpenCVModules_INCLUDE_DIR}")
  foreach(_library ${_cloudforge_opencv_libraries})
    set_property(TARGET OpenCVModules::OpenCVModules APPEND PROPERTY
      INTERFACE_LINK_LIBRARIES "${${_library}}")
  endforeach()
endif()
