#pragma once
// Pinhole camera in the OpenCV convention: camera x right, y down, z forward (into the scene).
// Image coordinates are continuous: pixel (i, j) covers [i, i+1) x [j, j+1), its centre at
// (i + 0.5, j + 0.5). grid_sample coordinates (align_corners=false) are then 2 u / W - 1.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace skelmo::render {

struct Camera {
  int width = 256, height = 256;
  float fx = 256, fy = 256, cx = 128, cy = 128;            // intrinsics in pixels
  Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();  // world -> camera
  Eigen::Vector3f translation = Eigen::Vector3f::Zero();   // world -> camera

  // A camera at `eye` looking at `target`, with `up` pointing up in the image; vertical field of
  // view in degrees, principal point at the image centre.
  static Camera look_at(const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
                        const Eigen::Vector3f& up, float fov_y_degrees, int width, int height);

  Eigen::Vector3f to_camera(const Eigen::Vector3f& world) const {
    return rotation * world + translation;
  }
  Eigen::Vector3f position() const { return -rotation.transpose() * translation; }
  // Continuous image coordinates of a camera-space point with z > 0.
  Eigen::Vector2f project_camera(const Eigen::Vector3f& c) const {
    return {fx * c.x() / c.z() + cx, fy * c.y() / c.z() + cy};
  }
  Eigen::Vector2f project(const Eigen::Vector3f& world) const {
    return project_camera(to_camera(world));
  }
  // The same camera for an image `factor` times larger (supersampling).
  Camera scaled(int factor) const;

  // {"width", "height", "fx", "fy", "cx", "cy", "world_to_camera": 4x4 row-major, "position"}.
  std::string to_json() const;
  // The inverse of to_json (a dataset sample's video camera); InputError naming `where` when a
  // field is missing or malformed.
  static Camera from_json(const std::string& json, const std::string& where);
};

}  // namespace skelmo::render
