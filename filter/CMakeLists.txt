# filter: ORB features, matching between frames and the dynamic-point decisions (DOE and its
# ablations), usable on its own by a SLAM system. Depends on core only; sim and filter never include
# each other.
doe_add_library(filter
  SOURCES
    depth_motion.cc
    dynamic_filter.cc
    evaluation.cc
    external_score.cc
    frame_inputs.cc
    hog_detector.cc
    matcher.cc
    overlay.cc
    pipeline.cc
    variant_filter.cc
    orb_extractor.cc
  DEPS
    doe::core nlohmann_json::nlohmann_json TBB::tbb
    opencv_core opencv_imgproc opencv_features2d opencv_calib3d opencv_objdetect opencv_imgcodecs opencv_video
)
