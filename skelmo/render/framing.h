#pragma once
// How the protocol's front camera frames a character (DESIGN.md, "Videos"): it stays 2 m away
// and its field of view is chosen so that the frame spans kFrameMargin times the rest joints'
// largest height |y| or distance from the vertical axis hypot(x, z) on each side of the origin.
// A character then fills much of its driving video whatever its proportions (a long bird seen
// from the front is small in a fixed 50 degree view: a few pixels at 64 px), and stays in it
// when it turns about the vertical axis: framed on |x| and |y| alone (dataset format 2), a fish
// or a snake seen end-on left the frame as it turned side-on (20-50% of its joints outside).
// The sampler assumes users' videos are framed on the character the same way (centre crop),
// and the model's joint_grid_place places joints by it.
#include <Eigen/Core>
#include <vector>

namespace skelmo::render {

inline constexpr float kFrameMargin = 1.4f;
inline constexpr float kMinFrameHalfExtent = 0.1f;  // normalized units; a point-like rig

// Half the side of the square the framed camera sees at the origin's depth.
float frame_half_extent(const std::vector<Eigen::Vector3f>& rest_joints);

// The vertical field of view, in degrees, that frames those joints from `distance`; `scale`
// multiplies the half extent (>1 shows more around the character).
float framed_fov_degrees(const std::vector<Eigen::Vector3f>& rest_joints, float distance,
                         float scale = 1.0f);

}  // namespace skelmo::render
