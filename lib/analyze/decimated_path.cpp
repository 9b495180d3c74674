#include "decimated_path.h"

namespace edgep4 {

DecimatedPath::DecimatedPath() { points_.reserve(kTrajectoryPoints); }

void DecimatedPath::add(TrajectoryPoint p) {
  last_ = p;
  const std::uint64_t i = n_++;
  if (i % stride_ != 0) return;
  if (points_.size() == kTrajectoryPoints) {
    for (std::size_t k = 0; k < points_.size() / 2; ++k) points_[k] = points_[2 * k];
    points_.resize(points_.size() / 2);
    stride_ *= 2;
    if (i % stride_ != 0) return;
  }
  points_.push_back(p);
}

std::vector<TrajectoryPoint> DecimatedPath::points() const {
  std::vector<TrajectoryPoint> out = points_;
  const bool last_on_grid = n_ == 0 || (n_ - 1) % stride_ == 0;
  if (last_on_grid) return out;
  // The path must end where it ends; when the grid already fills the bound, the last point
  // takes the place of the grid's last instead of exceeding it.
  if (out.size() == kTrajectoryPoints) out.back() = last_;
  else out.push_back(last_);
  return out;
}

}  // namespace edgep4
