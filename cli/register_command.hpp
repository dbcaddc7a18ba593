#pragma once

#include <string>

namespace we::server {

struct RegisterCli {
  std::string source;
  std::string target;
  std::string method = "global_icp";
  double voxel_m = 0.0;  ///< 0: from the target's size
  bool json = false;
};

/// `wetexplorer register`: registers two PCD/PLY clouds and prints the 4x4
/// transform (p_target = T p_source), fitness, overlap and time; returns the
/// exit code (2 for unreadable input).
int run_register(const RegisterCli& cli);

}  // namespace we::server
