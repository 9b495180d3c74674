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
  if (n_ > 0 && (n_ - 1) % stride_ != 0) out.push_back(last_);  // always end where the path ends
  return out;
}

}  // namespace edgep4
