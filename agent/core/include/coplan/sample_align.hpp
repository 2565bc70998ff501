// What a robot's agent measures at a step's sampling time t from the streams a robot stack
// publishes (the robot seams' rule: agent.sensor / agent.pose = topic):
//  - the reading: the latest sample stamped at or before t and no older than max_age_s; a newer
//    one (stamped after t) is not used for t;
//  - the pose: interpolated linearly between the samples bracketing t when both are within
//    max_age_s of t, else the latest one at or before t no older than max_age_s (held, not
//    extrapolated); its std the larger of the samples' used;
//  - otherwise the measurement is invalid, with the reason: never an old value reused.
// Pure: the streams are given as stamped samples; the caller owns reception.
#pragma once
#include <deque>
#include <string>

namespace coplan {

struct StampedValue {
  double t_s = 0;
  double value = 0;
};
struct StampedPose {
  double t_s = 0;
  double x_m = 0, y_m = 0;
  double std_m = 0;  // 1-sigma of x and y (PoseStdM of the reported covariance), m
};
// The 1-sigma of a position from its covariance: the square root of the larger eigenvalue (the
// worst direction); 0 for an exact pose, NaN when the covariance is not one (negative, not finite).
double PoseStdM(double cov_xx, double cov_xy, double cov_yy);

enum class SampleVerdict { kOk, kNoSample, kStale };
const char* VerdictName(SampleVerdict v);

class SampleAligner {
 public:
  // max_age_s > 0; keep_s: how far back samples are kept (>= max_age_s).
  SampleAligner(double max_age_s, double keep_s);
  // Samples in any order (a late one is inserted in time order); ones older than keep_s before
  // the newest are dropped.
  void AddReading(const StampedValue& r);
  void AddPose(const StampedPose& p);
  // *stamp_s (when given): the reading's own instant.
  SampleVerdict ReadingAt(double t_s, double* value, double* stamp_s = nullptr) const;
  // *std_m (when given): the pose's std (between two samples, the larger of theirs).
  SampleVerdict PoseAt(double t_s, double* x_m, double* y_m, double* std_m = nullptr) const;
  // The newest pose of all (false when none): where to say the robot is when no pose is usable.
  bool LatestPose(double* x_m, double* y_m) const;

 private:
  template <class T>
  void Insert(std::deque<T>* q, const T& s);
  double max_age_s_, keep_s_;
  std::deque<StampedValue> readings_;
  std::deque<StampedPose> poses_;
};

}  // namespace coplan
