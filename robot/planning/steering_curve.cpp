#include "robot/planning/steering_curve.hpp"

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <tuple>

#include "robot/geometry/angles.hpp"

namespace we::planning {

namespace ob = ompl::base;

struct SteeringCurve::Impl {
  Impl(CurveKind kind, double r) {
    if (kind == CurveKind::kReedsShepp) {
      rs = std::make_shared<ob::ReedsSheppStateSpace>(r);
      space = rs;
    } else {
      dubins = std::make_shared<ob::DubinsStateSpace>(r, /*isSymmetric=*/false);
      space = dubins;
    }
    ob::RealVectorBounds b(2);
    b.setLow(-1e6);
    b.setHigh(1e6);
    space->setBounds(b);
    a = space->allocState();
    b_ = space->allocState();
    s = space->allocState();
  }
  ~Impl() {
    space->freeState(a);
    space->freeState(b_);
    space->freeState(s);
  }
  void set(ob::State* st, const geometry::Pose2& p) const {
    auto* se2 = st->as<ob::SE2StateSpace::StateType>();
    se2->setXY(p.x, p.y);
    se2->setYaw(p.yaw);
  }
  std::shared_ptr<ob::ReedsSheppStateSpace> rs;
  std::shared_ptr<ob::DubinsStateSpace> dubins;
  std::shared_ptr<ob::SE2StateSpace> space;
  ob::State* a;
  ob::State* b_;
  ob::State* s;
};

SteeringCurve::SteeringCurve(CurveKind kind, double turning_radius_m)
    : impl_(std::make_unique<Impl>(kind, turning_radius_m)),
      kind_(kind),
      radius_(turning_radius_m) {}
SteeringCurve::~SteeringCurve() = default;

double SteeringCurve::distance(const geometry::Pose2& from, const geometry::Pose2& to) const {
  impl_->set(impl_->a, from);
  impl_->set(impl_->b_, to);
  return impl_->space->distance(impl_->a, impl_->b_);
}

Path SteeringCurve::sample(const geometry::Pose2& from, const geometry::Pose2& to,
                           double step_m) const {
  impl_->set(impl_->a, from);
  impl_->set(impl_->b_, to);
  // Signed segment lengths in units of the radius (negative: reversing).
  double seg_len[5] = {0, 0, 0, 0, 0};
  double total = 0.0;
  ob::ReedsSheppStateSpace::ReedsSheppPath rs_path;
  ob::DubinsStateSpace::DubinsPath dubins_path;
  if (impl_->rs) {  // the same curve interpolate() computes
    rs_path = impl_->rs->reedsShepp(impl_->a, impl_->b_);
    for (int i = 0; i < 5; ++i) seg_len[i] = rs_path.length_[i];
    total = rs_path.length();
  } else {
    dubins_path = impl_->dubins->dubins(impl_->a, impl_->b_);
    for (int i = 0; i < 3; ++i) seg_len[i] = dubins_path.length_[i];
    total = dubins_path.length();
  }
  const double length = total * radius_;
  Path out;
  if (!(length > 0.0)) {
    out.push_back({to.x, to.y, to.yaw, false, 0.0});
    return out;
  }
  const int n = std::max(1, static_cast<int>(std::ceil(length / step_m)));
  // Arc-length boundaries of the signed segments tell the direction.
  double seg_end[5];
  bool seg_rev[5];
  double acc = 0.0;
  for (int i = 0; i < 5; ++i) {
    acc += std::abs(seg_len[i]) * radius_;
    seg_end[i] = acc;
    seg_rev[i] = seg_len[i] < 0.0;
  }
  // The caching overload: the curve is computed on the first call only.
  bool first = true;
  for (int i = 1; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    if (impl_->rs) {
      impl_->rs->interpolate(impl_->a, impl_->b_, t, first, rs_path, impl_->s);
    } else {
      impl_->dubins->interpolate(impl_->a, impl_->b_, t, first, dubins_path, impl_->s);
    }
    const auto* se2 = impl_->s->as<ob::SE2StateSpace::StateType>();
    const double s_mid = (t - 0.5 / n) * length;
    bool rev = false;
    for (int k = 0; k < 5; ++k) {
      if (s_mid <= seg_end[k] + 1e-12) {
        rev = seg_rev[k];
        break;
      }
    }
    out.push_back({se2->getX(), se2->getY(), se2->getYaw(), rev, 0.0});
  }
  return out;
}

namespace {
using TableKey = std::tuple<int, double, double, double, int>;
std::mutex g_tables_mutex;
std::map<TableKey, std::weak_ptr<const std::vector<float>>> g_tables;
}  // namespace

DistanceTable::DistanceTable(CurveKind kind, double turning_radius_m, double half_window_m,
                             double cell_m, int angle_bins)
    : half_window_(half_window_m), cell_(cell_m), bins_(angle_bins) {
  side_ = 2 * static_cast<int>(std::ceil(half_window_m / cell_m)) + 1;
  const TableKey key{static_cast<int>(kind), turning_radius_m, half_window_m, cell_m, angle_bins};
  std::lock_guard lock(g_tables_mutex);
  if (auto existing = g_tables[key].lock()) {
    table_ = existing;
    return;
  }
  auto table =
      std::make_shared<std::vector<float>>(static_cast<std::size_t>(side_) * side_ * bins_);
  const SteeringCurve curve(kind, turning_radius_m);
  const int half = side_ / 2;
  for (int iy = 0; iy < side_; ++iy) {
    for (int ix = 0; ix < side_; ++ix) {
      for (int b = 0; b < bins_; ++b) {
        const geometry::Pose2 from{(ix - half) * cell_, (iy - half) * cell_,
                                   2.0 * geometry::kPi * b / bins_};
        (*table)[(static_cast<std::size_t>(iy) * side_ + ix) * bins_ + b] =
            static_cast<float>(curve.distance(from, {0.0, 0.0, 0.0}));
      }
    }
  }
  g_tables[key] = table;
  table_ = std::move(table);
}

double DistanceTable::lookup(double x_rel, double y_rel, int rel_bin) const {
  const int half = side_ / 2;
  const int ix = static_cast<int>(std::lround(x_rel / cell_)) + half;
  const int iy = static_cast<int>(std::lround(y_rel / cell_)) + half;
  if (ix < 0 || iy < 0 || ix >= side_ || iy >= side_) return std::hypot(x_rel, y_rel);
  // Snapping to the table cell can overstate the distance by up to half a
  // cell diagonal; subtracting it keeps the heuristic a lower bound.
  const double d = (*table_)[(static_cast<std::size_t>(iy) * side_ + ix) * bins_ +
                             ((rel_bin % bins_) + bins_) % bins_];
  return std::max(0.0, d - 0.7072 * cell_);
}

}  // namespace we::planning
