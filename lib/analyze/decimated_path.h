#pragma once
// The x-y path of an operator-command stream for the report's trajectory plot, in fixed
// memory however long the capture is.
#include <cstdint>
#include <vector>

#include "report.h"

namespace edgep4 {

// Keeps every stride-th point and doubles the stride when full, so any length fits.
class DecimatedPath {
 public:
  DecimatedPath();
  void add(TrajectoryPoint p);
  // At most kTrajectoryPoints: the first point, every stride-th, and the last point added.
  std::vector<TrajectoryPoint> points() const;

 private:
  std::vector<TrajectoryPoint> points_;
  TrajectoryPoint last_;
  std::uint64_t n_ = 0, stride_ = 1;
};

}  // namespace edgep4
