#include "poscom/core/error.h"
#include "poscom/render/scene.h"

#include <opencv2/core/eigen.hpp>

namespace poscom {

void save_calibration(const Scene &scene, const std::string &path) {
  const Eigen::Isometry3d T = right_from_left(scene);
  const PinholeCamera &c1 = scene.cameras[0].intrinsics;
  const PinholeCamera &c2 = scene.cameras[1].intrinsics;
  if (c1.width != c2.width || c1.height != c2.height)
    throw Error(path + ": image_width: the two cameras differ in image size");
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::WRITE);
  } catch (const cv::Exception &e) {
    throw Error(path + ": cannot write: " + e.what());
  }
  if (!fs.isOpened())
    throw Error(path + ": cannot open for writing");
  cv::Mat K1, D1, K2, D2, R, Tm, W;
  cv::eigen2cv(c1.K, K1);
  cv::eigen2cv(Eigen::Matrix<double, 1, 5>(c1.D.transpose()), D1);
  cv::eigen2cv(c2.K, K2);
  cv::eigen2cv(Eigen::Matrix<double, 1, 5>(c2.D.transpose()), D2);
  cv::eigen2cv(Eigen::Matrix3d(T.linear()), R);
  cv::eigen2cv(Eigen::Vector3d(T.translation()), Tm);
  // World = the cell frame of the scene; world_from_left places the rig.
  cv::eigen2cv(Eigen::Matrix4d(scene.cameras[0].T_cam_world.inverse().matrix()),
               W);
  fs << "model"
     << "pinhole";
  fs << "image_width" << c1.width << "image_height" << c1.height;
  fs << "K1" << K1 << "D1" << D1 << "K2" << K2 << "D2" << D2;
  fs << "R" << R << "T" << Tm << "world_from_left" << W;
  fs.release();
}

} // namespace poscom
