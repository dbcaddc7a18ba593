#include "cli/register_command.hpp"

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "robot/perception/registration.hpp"

namespace we::server {

int run_register(const RegisterCli& cli) {
  perception::RegistrationMethod method;
  if (!perception::registration_method_from_string(cli.method, method)) {
    std::cerr << "wetexplorer register: unknown method '" << cli.method
              << "' (expected icp, global or global_icp)\n";
    return 2;
  }
  const auto source = perception::load_point_cloud(cli.source);
  if (!source.ok()) {
    std::cerr << "wetexplorer register: " << source.error << "\n";
    return 2;
  }
  const auto target = perception::load_point_cloud(cli.target);
  if (!target.ok()) {
    std::cerr << "wetexplorer register: " << target.error << "\n";
    return 2;
  }
  perception::RegistrationParams params;
  params.voxel_m = cli.voxel_m;
  const auto r = perception::register_clouds(source.cloud, target.cloud, method, params);
  const Eigen::Matrix4d& T = r.T_target_source.matrix();
  if (cli.json) {
    nlohmann::json m = nlohmann::json::array();
    for (int i = 0; i < 4; ++i) m.push_back({T(i, 0), T(i, 1), T(i, 2), T(i, 3)});
    nlohmann::json out{{"method", cli.method},
                       {"converged", r.converged},
                       {"transform", m},
                       {"fitness", r.fitness},
                       {"overlap", r.overlap},
                       {"time_ms", r.time_ms},
                       {"source_points", r.source_points},
                       {"target_points", r.target_points}};
    if (!r.message.empty()) out["message"] = r.message;
    std::cout << out.dump() << "\n";
  } else {
    std::printf("%s: %s in %.1f ms (%zu source, %zu target points after downsampling)\n",
                cli.method.c_str(), r.converged ? "converged" : "did not converge", r.time_ms,
                r.source_points, r.target_points);
    if (!r.message.empty()) std::printf("  %s\n", r.message.c_str());
    for (int i = 0; i < 4; ++i)
      std::printf("  %10.6f %10.6f %10.6f %10.6f\n", T(i, 0), T(i, 1), T(i, 2), T(i, 3));
    std::printf("fitness %.3g m^2, overlap %.3f\n", r.fitness, r.overlap);
  }
  return r.converged ? 0 : 1;
}

}  // namespace we::server
