# slam: the RGB-D tracker (pose optimisation, local bundle adjustment, map, tracking) and the
# sequence runner behind `doe track`. Depends on core and filter.
doe_add_library(slam
  SOURCES
    bundle_adjuster.cc
    map.cc
    opencv_odometry.cc
    pose_optimizer.cc
    sequence_runner.cc
    variant_result.cc
    tracker.cc
  DEPS
    doe::core doe::filter Ceres::ceres TBB::tbb nlohmann_json::nlohmann_json
    opencv_core opencv_calib3d opencv_imgproc opencv_rgbd
)
