// An agent's seams to its robot, chosen per agent in the scenario: where its reading
// comes from (agent.sensor: sim, topic = coplan/SensorReading from the robot's sensor driver, k30
// = the serial driver, asked every agent.k30.period_s in a thread of its own), where it is
// (agent.pose: sim, topic = coplan/Pose from the robot's localisation) and how it moves
// (agent.motion: sim, topic = coplan/MotionGoal to the robot's controller). Or ROS 2's own robot
// topics under the robot's namespace (agent.ros2): sensor ros2_gas = olfaction_msgs/GasSensor (in
// the scenario's units, others refused), pose ros2_odometry = nav_msgs/Odometry (its odom frame
// placed in the domain by agent.ros2.odom_frame and odom_yaw_rad), motion ros2_twist =
// geometry_msgs/Twist on cmd_vel from the agent's tracking controller (tracking.hpp), sent with
// every odometry message, zero when the mission ends or no waypoint came for
// runtime.agent_timeout_s. Real time only.
//
// The rule at step k's sampling time t_k (SampleAligner): the reading is the latest stamped at or
// before t_k and no older than agent.max_age_s; the position is the pose at the reading's own
// instant (interpolated between the poses about it), or at t_k for a simulated reading. A
// reading or pose that is missing or stale makes the step's Measurement invalid (counted here,
// and by the fusion as a reading it could not use), never an old value reused.
#pragma once
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>

#include <Eigen/Core>

#include "coplan/node.hpp"
#include "coplan/ros2_std.hpp"
#include "coplan/sample_align.hpp"
#include "coplan/tracking.hpp"

namespace coplan {

class K30Poller;

class RobotLink {
 public:
  // Nothing to link (every seam simulated): nullptr.
  static std::unique_ptr<RobotLink> Open(Node& node, int id);
  RobotLink(Node& node, int id);
  ~RobotLink();

  struct Sample {
    double value = 0;      // NaN when invalid
    Eigen::Vector2d pos;   // where the reading was taken (the last known pose when it is invalid)
    double pos_std_m = 0;  // the pose's reported 1-sigma (PoseStdM), m; 0 without a robot's pose
    long long stamp_ns = 0;
    bool valid = false;
  };
  // Step k's reading and where it was taken. simulated(pos) is the simulated sensor's reading
  // there (called exactly once per step, so its noise stream stays aligned), used when the
  // sensor is simulated. `fallback` is the position to report when no pose is known yet.
  Sample At(int k, const std::function<double(const Eigen::Vector2d&)>& simulated, const Eigen::Vector2d& fallback);
  bool moves_robot() const { return goals_ != nullptr || cmd_ != nullptr; }
  bool pose_from_robot() const { return poses_ != nullptr || odom_ != nullptr; }
  // agent.sensor = sim: the reading is the simulated sensor's at the robot's pose.
  bool simulated_sensor() const { return !readings_ && !k30_ && !gas_; }
  // The goal of step `step` for the robot's controller (agent.motion = topic), or the target the
  // tracking controller steers to (ros2_twist).
  void Goal(int step, const Eigen::Vector2d& target, double speed_limit_m_s);
  // ros2_twist: a zero Twist now, and no other after (the mission ended).
  void Stop();
  // Writers and readers a mission needs matched before it starts (the robot stack's).
  std::vector<PeerNeed> Needs();
  // One line on stderr: the samples used, missing and stale, per stream.
  void PrintCounts() const;

 private:
  double Seconds(long long ns) const;  // since the mission's step 0: SampleAligner's clock
  void Drain();
  void DrainRos2();
  // An odometry message in the domain: position, heading, the position's std (false: not usable).
  bool InDomain(const wire::Odometry& o, Eigen::Vector2d* pos, double* heading, double* sd) const;
  void Steer(const wire::Odometry& o);  // the odometry reader's callback (ros2_twist)
  void OpenRos2();
  Node& node_;
  const int id_;
  const config::Agent& cfg_;
  const double epoch_ns_;
  SampleAligner aligner_;
  std::unique_ptr<Reader<wire::SensorReading>> readings_;
  std::unique_ptr<Reader<wire::Pose>> poses_;
  std::unique_ptr<Writer<wire::MotionGoal>> goals_;
  std::unique_ptr<K30Poller> k30_;
  struct Counts {
    long long steps = 0, invalid = 0;
    long long reading_missing = 0, reading_stale = 0, pose_missing = 0, pose_stale = 0;
    long long refused_by_driver = 0;  // samples their driver said were not valid
    long long refused_units = 0;      // GasSensor readings in other units than the scenario's
  } counts_;
  // The ROS 2 seams (agent.ros2): the odom frame's origin and heading in the domain, the units
  // the GasSensor readings must be in, the topics.
  Eigen::Vector2d odom_origin_ = Eigen::Vector2d::Zero();
  double odom_yaw_ = 0;
  uint8_t gas_units_ = 0;
  std::string odom_topic_, gas_topic_, cmd_topic_;
  std::unique_ptr<Reader<wire::GasSensor>> gas_;
  std::unique_ptr<Writer<wire::Twist>> cmd_;
  // The tracking controller's state, shared with the odometry reader's callback.
  std::mutex steer_mu_;
  TrackingLimits limits_;
  Eigen::Vector2d target_ = Eigen::Vector2d::Zero();
  bool has_target_ = false, stopped_ = false, silent_said_ = false;
  std::chrono::steady_clock::time_point last_goal_;
  long long twists_ = 0;
  std::unique_ptr<Reader<wire::Odometry>> odom_;  // last: its callback uses the above
};

}  // namespace coplan
