#pragma once
// What of a frame is the character: the pixels whose colour differs from the backdrop's, the
// backdrop read row by row from the frame's left and right borders. Right for the flat and
// vertically graded backdrops of rendered videos (and a plain studio wall), not for cluttered
// footage or textured backdrops (give masks there). torch-free.
#include <opencv2/core.hpp>

namespace skelmo::fit {

// rgb CV_8UC3 -> CV_8U, 255 = foreground: a pixel whose colour differs by more than `threshold`
// (0-255) in some channel from its row's backdrop colour, less specks of 1-2 pixels. Throws
// InputError for anything but an 8-bit RGB image of at least 2x2 pixels.
cv::Mat foreground_mask(const cv::Mat& rgb, int threshold);

// rgb and backdrop CV_8UC3 of one size -> CV_8U, 255 where some channel differs by more than
// `threshold` (0-255): foreground_mask's test against a backdrop known per pixel (a still
// camera's temporal median, sample/subject_framing.h).
cv::Mat differs_from(const cv::Mat& rgb, const cv::Mat& backdrop, int threshold);

// Whether foreground_mask can read the frame (8-bit RGB): its backdrop is flat or graded down the
// frame, so that each row's two borders agree to `threshold` (0-255) on most rows. A textured
// backdrop (noise, clutter) differs between them and makes the mask half backdrop.
bool plain_backdrop(const cv::Mat& rgb, int threshold);

}  // namespace skelmo::fit
