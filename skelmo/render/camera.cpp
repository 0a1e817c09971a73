#include "skelmo/render/camera.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "skelmo/core/error.h"

namespace skelmo::render {

Camera Camera::look_at(const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
                       const Eigen::Vector3f& up, float fov_y_degrees, int width, int height) {
  if (width < 1 || height < 1)
    throw InputError("camera: image size " + std::to_string(width) + "x" + std::to_string(height) +
                     " must be at least 1x1");
  if (!(fov_y_degrees > 0.0f && fov_y_degrees < 180.0f))
    throw InputError("camera: field of view " + std::to_string(fov_y_degrees) +
                     " must be in (0, 180) degrees");
  const Eigen::Vector3f forward = (target - eye).normalized();
  Eigen::Vector3f right = forward.cross(up);
  if (right.norm() < 1e-6f) throw InputError("camera: up vector is parallel to the view direction");
  right.normalize();
  const Eigen::Vector3f down = forward.cross(right);
  Camera cam;
  cam.width = width;
  cam.height = height;
  cam.fy = 0.5f * float(height) / std::tan(0.5f * fov_y_degrees * float(M_PI) / 180.0f);
  cam.fx = cam.fy;  // square pixels
  cam.cx = 0.5f * float(width);
  cam.cy = 0.5f * float(height);
  cam.rotation.row(0) = right.transpose();
  cam.rotation.row(1) = down.transpose();
  cam.rotation.row(2) = forward.transpose();
  cam.translation = -cam.rotation * eye;
  return cam;
}

Camera Camera::scaled(int factor) const {
  Camera c = *this;
  c.width *= factor;
  c.height *= factor;
  c.fx *= float(factor);
  c.fy *= float(factor);
  c.cx *= float(factor);
  c.cy *= float(factor);
  return c;
}

std::string Camera::to_json() const {
  nlohmann::json m = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c)
      row.push_back(r < 3 ? (c < 3 ? rotation(r, c) : translation(r)) : (c < 3 ? 0.0f : 1.0f));
    m.push_back(row);
  }
  const Eigen::Vector3f p = position();
  const nlohmann::json j = {
      {"width", width},
      {"height", height},
      {"fx", fx},
      {"fy", fy},
      {"cx", cx},
      {"cy", cy},
      {"convention", "opencv: x right, y down, z forward; pixel centres at i+0.5"},
      {"world_to_camera", m},
      {"position", {p.x(), p.y(), p.z()}}};
  return j.dump(2);
}

Camera Camera::from_json(const std::string& json, const std::string& where) {
  try {
    const nlohmann::json j = nlohmann::json::parse(json);
    Camera cam;
    j.at("width").get_to(cam.width);
    j.at("height").get_to(cam.height);
    j.at("fx").get_to(cam.fx);
    j.at("fy").get_to(cam.fy);
    j.at("cx").get_to(cam.cx);
    j.at("cy").get_to(cam.cy);
    const nlohmann::json& m = j.at("world_to_camera");
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) cam.rotation(r, c) = m.at(r).at(c).get<float>();
      cam.translation(r) = m.at(r).at(3).get<float>();
    }
    return cam;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + ": camera: " + e.what());
  }
}

}  // namespace skelmo::render
