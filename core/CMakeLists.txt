# core: the vocabulary every layer speaks - camera, pose, images, TUM datasets, trajectory metrics.
doe_add_library(core
  SOURCES
    association.cc
    camera.cc
    camera_yaml.cc
    detections.cc
    dynamic_share.cc
    error.cc
    image.cc
    output_folder.cc
    png_reader.cc
    png_writer.cc
    metrics.cc
    metrics_json.cc
    dataset_camera.cc
    pose.cc
    text.cc
    trajectory.cc
    tum_dataset.cc
  DEPS
    Eigen3::Eigen
    nlohmann_json::nlohmann_json
    opencv_core opencv_imgproc opencv_imgcodecs
    PkgConfig::LIBDEFLATE
    PkgConfig::LIBISAL
)
