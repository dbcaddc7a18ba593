#pragma once

#include <filesystem>
#include <string>

#include "robot/hal/camera.hpp"

namespace we::sim {

/// Writes `<stem>_rgb.png` (8-bit colour) and `<stem>_depth.png` (16-bit,
/// millimetres, 0 = no depth: the convention of ROS depth images and Orbbec's
/// SDK) into `dir`. Returns an error message, empty on success.
std::string write_rgbd_png(const hal::RgbdFrame& frame, const std::filesystem::path& dir,
                           const std::string& stem);

}  // namespace we::sim
