// coplan-robot-sim: the robot stack of one agent, simulated, for tests and demos. It
// drives a unicycle (unicycle.hpp) to the agent's latest MotionGoal, the goal acted on a
// controller lag after it arrived; publishes its Pose (with noise) at robot.pose_rate_hz and a
// SensorReading of the scenario's truth at its true position at the sensor's rate: once per
// mission step just before the step's start (robot.sensor_rate_hz = 0) or at a rate of its own.
// With --pty the readings are served as a K30 on a pseudo-terminal instead (k30_pty.hpp). With
// --ros2 it is a ROS 2 robot: it follows geometry_msgs/Twist on its cmd_vel (halting after
// runtime.agent_timeout_s of silence, as a robot base's watchdog does) and publishes
// nav_msgs/Odometry in its odom frame (agent.ros2.odom_frame) and olfaction_msgs/GasSensor.
// Rates are of the wall clock (what a robot's drivers do); the robot's motion and the field are
// in mission time, which runs at runtime.rate times the wall clock.
#include "robot_node.hpp"

#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "coplan/agent_config.hpp"
#include "coplan/random.hpp"
#include "coplan/ros2_std.hpp"
#include "coplan/sensor.hpp"
#include "coplan/truth_file.hpp"
#include "coplan/unicycle.hpp"

#include "k30_pty.hpp"

namespace coplan {

namespace {

using Clock = std::chrono::system_clock;

// In step with the mission, a reading is taken this share of a step before the step's start (at
// rate 20: 5 ms, time enough to reach the agent on one host or a LAN). Served as a K30, the
// reading is refreshed kPtyRefreshPerStep times a step: the driver asks when it likes and must
// get what the sensor sees where the robot is then.
constexpr double kReadingLeadShare = 0.1;
constexpr int kPtyRefreshPerStep = 10;

struct K30Fault {
  enum Kind { kCrc, kSilent, kClose } kind;
  int step;
  double seconds;
  bool done = false;
};

K30Fault ParseK30Fault(const std::string& s) {
  const std::string bad = "--k30-fault " + s + ": expected crc@STEP, silent@STEP:SECONDS or close@STEP:SECONDS";
  const size_t at = s.find('@');
  if (at == std::string::npos) throw InputError(bad);
  const std::string kind = s.substr(0, at), rest = s.substr(at + 1);
  K30Fault f{kind == "crc" ? K30Fault::kCrc : kind == "silent" ? K30Fault::kSilent : K30Fault::kClose, 0, 0};
  if (kind != "crc" && kind != "silent" && kind != "close") throw InputError(bad);
  const size_t colon = rest.find(':');
  if ((colon == std::string::npos) != (f.kind == K30Fault::kCrc)) throw InputError(bad);
  try {
    size_t used = 0;
    const std::string step = rest.substr(0, colon);
    f.step = std::stoi(step, &used);
    if (used != step.size() || f.step < 0) throw InputError(bad);
    if (colon != std::string::npos) {
      const std::string secs = rest.substr(colon + 1);
      f.seconds = std::stod(secs, &used);
      if (used != secs.size() || !(f.seconds > 0) || f.seconds > 3600)
        throw InputError(bad + " (SECONDS in (0, 3600])");
    }
  } catch (const std::logic_error&) {
    throw InputError(bad);
  }
  return f;
}

class RobotSim {
 public:
  RobotSim(const NodeArgs& a, const RobotArgs& r);
  int Run();

 private:
  double MissionTime(Clock::time_point t) const;
  Clock::time_point NextReading(Clock::time_point after) const;
  void TakeGoals(Clock::time_point until);
  void TakeTwists(Clock::time_point until);
  void Watchdog();
  void PublishPose(Clock::time_point t);
  void PublishOdometry(Clock::time_point t);
  void WriteReport(const std::string& path) const;
  void Read(Clock::time_point t);
  void InjectFaults(int step);

  Node node_;
  const MissionLayout& lo_;
  const SensorOptions sensor_options_;
  const config::Robot& cfg_;
  const int id_;
  AgentRef me_;
  std::unique_ptr<FieldSource> truth_;
  SimulatedSensor sensor_;
  GaussianStream pose_noise_;
  std::optional<Unicycle> robot_;
  std::unique_ptr<Reader<wire::MotionGoal>> goals_;
  std::unique_ptr<Writer<wire::Pose>> pose_;
  std::unique_ptr<Writer<wire::SensorReading>> reading_;
  std::unique_ptr<K30Pty> pty_;
  std::vector<K30Fault> faults_;
  long long goals_taken_ = 0, poses_ = 0, readings_ = 0;
  // --ros2: the topics, the odom frame in the domain, and how it was commanded and stopped.
  std::unique_ptr<Reader<wire::Twist>> twists_;
  std::unique_ptr<Writer<wire::Odometry>> odom_;
  std::unique_ptr<Writer<wire::GasSensor>> gas_;
  Eigen::Vector2d odom_origin_ = Eigen::Vector2d::Zero();
  double odom_yaw_ = 0;
  uint8_t gas_units_ = 0;
  Clock::time_point last_twist_;
  bool moving_ = false, halted_ = false;
  long long twists_taken_ = 0;
  double last_move_s_ = -1, stopped_s_ = -1, stop_wall_after_last_twist_s_ = -1;  // mission s, wall s
  std::string stop_reason_ = "none";
  std::string report_;
};

RobotSim::RobotSim(const NodeArgs& a, const RobotArgs& r)
    : node_(a, ParticipantName("robot", r.id)),
      lo_(node_.layout()),
      sensor_options_(SensorOptionsFor(node_.scenario())),
      cfg_(node_.scenario().robot()),
      id_(r.id),
      me_(AgentSlot(lo_, r.id)),
      truth_(MakeFieldSource(node_.scenario(), a.truth_file)),
      // The agent's own noise stream: a robot's readings are those the simulated agent would take.
      sensor_(truth_.get(), sensor_options_, AgentSeed(lo_.seed, me_.formation, me_.slot)),
      pose_noise_(AgentSeed(lo_.seed ^ 0x9e3779b97f4a7c15ull, me_.formation, me_.slot)) {
  if (!node_.realtime()) throw InputError("runtime.mode is lockstep: a robot runs on the wall clock (--mode realtime)");
  report_ = r.report;
  for (const auto& f : r.k30_faults) faults_.push_back(ParseK30Fault(f));
  if (!faults_.empty() && r.pty.empty())
    throw InputError("--k30-fault: needs --pty (the faults are of the K30's byte stream)");
  UnicycleLimits lim;
  lim.max_speed_m_s = cfg_.max_speed_m_s();
  lim.max_accel_m_s2 = cfg_.max_accel_m_s2();
  lim.max_turn_rad_s = cfg_.max_turn_rad_s();
  lim.lag_s = cfg_.lag_steps() * lo_.ts_s;
  UnicycleState start;
  const Eigen::Vector2d p = InitialPositions(lo_.formations[me_.formation])[me_.slot];
  start.x_m = p.x();
  start.y_m = p.y();
  robot_.emplace(start, lim);
  if (r.ros2) {
    if (!r.pty.empty()) throw InputError("--ros2 with --pty: a ROS 2 robot publishes its readings as GasSensor");
    const config::Agent& ag = node_.scenario().agent();
    const Ros2RobotTopics topics = Ros2TopicsOf(ag, id_);
    if (ag.ros2().odom_frame() == "start") odom_origin_ = p;
    odom_yaw_ = ag.ros2().odom_yaw_rad();
    gas_units_ = wire::GasUnitsOf(node_.scenario().output().units());
    twists_ = node_.dds().CreateStdReader<wire::Twist>(topics.cmd_vel);
    odom_ = node_.dds().CreateStdWriter<wire::Odometry>(topics.odom);
    gas_ = node_.dds().CreateStdWriter<wire::GasSensor>(topics.gas);
    last_twist_ = Clock::now();
    return;
  }
  const std::vector<std::string> mine = {AgentPartition(id_)};  // its agent's only (qos.hpp)
  goals_ = node_.dds().CreateReader<wire::MotionGoal>(nullptr, mine);
  pose_ = node_.dds().CreateWriter<wire::Pose>(mine);
  if (r.pty.empty()) reading_ = node_.dds().CreateWriter<wire::SensorReading>(mine);
  else pty_ = std::make_unique<K30Pty>(r.pty);
}

double RobotSim::MissionTime(Clock::time_point t) const {
  const double period_s = std::chrono::duration<double>(node_.At(1, 0) - node_.At(0, 0)).count();
  return std::chrono::duration<double>(t - node_.At(0, 0)).count() / period_s * lo_.ts_s;
}

// The next reading's instant after `after`: just before a step's start (the sensor in step with
// the mission), or the sensor's own period.
Clock::time_point RobotSim::NextReading(Clock::time_point after) const {
  if (cfg_.sensor_rate_hz() > 0)
    return after +
           std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / cfg_.sensor_rate_hz()));
  const auto step = node_.At(1, 0) - node_.At(0, 0);
  if (pty_) return after + step / kPtyRefreshPerStep;
  const auto lead = std::chrono::duration_cast<Clock::duration>(step * kReadingLeadShare);
  int k = std::max(0, node_.NextStep() - 1);
  while (node_.At(k, 0) - lead <= after) ++k;
  return node_.At(k, 0) - lead;
}

void RobotSim::TakeGoals(Clock::time_point until) {
  auto mine = [&](const wire::MotionGoal& g) { return g.agent_id == id_; };
  wire::MotionGoal g;
  for (;;) {
    const auto left = until - Clock::now();
    if (!goals_->TakeIf(&g,
                        std::max(std::chrono::steady_clock::duration::zero(),
                                 std::chrono::duration_cast<std::chrono::steady_clock::duration>(left)),
                        mine))
      return;
    const double now = MissionTime(Clock::now());
    robot_->AdvanceTo(now);
    robot_->Goal(now, g.x_m, g.y_m, g.speed_limit_m_s);
    ++goals_taken_;
  }
}

void RobotSim::TakeTwists(Clock::time_point until) {
  wire::Twist t;
  for (;;) {
    const auto left = until - Clock::now();
    if (!twists_->Take(&t, std::max(std::chrono::steady_clock::duration::zero(),
                                    std::chrono::duration_cast<std::chrono::steady_clock::duration>(left))))
      return;
    const double now = MissionTime(Clock::now());
    robot_->AdvanceTo(now);
    robot_->Command(now, t.vx, t.wz);
    ++twists_taken_;
    last_twist_ = Clock::now();
    halted_ = false;
    const bool moves = t.vx != 0 || t.wz != 0;
    if (moves) last_move_s_ = now;
    if (moving_ && !moves) {
      stopped_s_ = now;
      stop_wall_after_last_twist_s_ = 0;
      stop_reason_ = "zero twist";
    }
    moving_ = moves;
  }
}

// A robot base's cmd_vel watchdog: it halts within runtime.agent_timeout_s of the last Twist. It
// fires at kWatchdogShare of it: the rest is room for a late wake-up of this process.
constexpr double kWatchdogShare = 0.75;

void RobotSim::Watchdog() {
  const auto silent = Clock::now() - last_twist_;
  if (halted_ || silent < kWatchdogShare * node_.agent_timeout()) return;
  halted_ = true;
  robot_->AdvanceTo(MissionTime(Clock::now()));
  robot_->Halt();
  if (moving_) {
    stopped_s_ = MissionTime(Clock::now());
    stop_wall_after_last_twist_s_ = std::chrono::duration<double>(silent).count();
    stop_reason_ = "watchdog";
  }
  moving_ = false;
  std::cerr << "coplan-robot-sim " << id_ << ": no Twist for "
            << std::chrono::duration_cast<std::chrono::milliseconds>(silent).count()
            << " ms: halted (its cmd_vel watchdog)\n";
}

void RobotSim::PublishOdometry(Clock::time_point t) {
  const UnicycleState& s = robot_->state();
  const double sd = cfg_.pose_noise_m();
  // Its odom frame: the domain's, moved to odom_origin_ and turned by odom_yaw_.
  const double c = std::cos(odom_yaw_), sn = std::sin(odom_yaw_);
  const Eigen::Vector2d d(s.x_m + sd * pose_noise_.Next() - odom_origin_.x(),
                          s.y_m + sd * pose_noise_.Next() - odom_origin_.y());
  wire::Odometry o;
  o.stamp = wire::ToRos2Time(std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count());
  o.frame_id = "odom";
  o.child_frame_id = "base_link";
  o.pose.x = c * d.x() + sn * d.y();
  o.pose.y = -sn * d.x() + c * d.y();
  const double yaw = s.heading_rad - odom_yaw_;
  o.pose.qz = std::sin(yaw / 2);
  o.pose.qw = std::cos(yaw / 2);
  o.pose_covariance[0] = o.pose_covariance[7] = sd * sd;
  o.vx = s.speed_m_s;
  odom_->Write(o);
  ++poses_;
}

void RobotSim::PublishPose(Clock::time_point t) {
  if (odom_) return PublishOdometry(t);
  const UnicycleState& s = robot_->state();
  wire::Pose p;
  p.agent_id = id_;
  p.stamp_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  const double sd = cfg_.pose_noise_m();
  p.x_m = s.x_m + sd * pose_noise_.Next();
  p.y_m = s.y_m + sd * pose_noise_.Next();
  p.heading_rad = s.heading_rad;
  p.cov_xx = p.cov_yy = sd * sd;
  p.valid = true;
  pose_->Write(p);
  ++poses_;
}

void RobotSim::Read(Clock::time_point t) {
  const UnicycleState& s = robot_->state();
  const double tau = MissionTime(t);
  const double v = sensor_.Measure(s.x_m, s.y_m, std::max(0.0, tau));
  ++readings_;
  if (pty_) {
    pty_->SetPpm(v + cfg_.k30_baseline_ppm());
    return;
  }
  if (gas_) {
    wire::GasSensor g;
    g.stamp = wire::ToRos2Time(std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count());
    g.frame_id = "gas_sensor";
    g.raw = v;
    g.raw_units = gas_units_;
    gas_->Write(g);
    PublishPose(t);
    return;
  }
  wire::SensorReading r;
  r.agent_id = id_;
  r.stamp_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  r.value = v;
  r.noise_std = sensor_options_.noise_std;
  r.valid = std::isfinite(v);
  reading_->Write(r);
  PublishPose(t);  // the pose at the reading's instant: the agent places the reading there
}

void RobotSim::InjectFaults(int step) {
  for (auto& f : faults_) {
    if (f.done || step < f.step) continue;
    f.done = true;
    const char* what = f.kind == K30Fault::kCrc      ? "a corrupted reply"
                       : f.kind == K30Fault::kSilent ? "silent"
                                                     : "closed";
    std::cerr << "coplan-robot-sim " << id_ << ": K30 fault at step " << step << ": " << what;
    if (f.kind != K30Fault::kCrc) std::cerr << " for " << f.seconds << " s";
    std::cerr << "\n";
    if (f.kind == K30Fault::kCrc) pty_->CorruptNextReply();
    else if (f.kind == K30Fault::kSilent) pty_->SilenceFor(std::chrono::duration<double>(f.seconds));
    else pty_->CloseFor(std::chrono::duration<double>(f.seconds));
  }
}

int RobotSim::Run() {
  const auto pose_period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / cfg_.pose_rate_hz()));
  // A ROS 2 robot stays up a watchdog's time past the mission's end: its agent's last Twist (zero)
  // comes then, or its watchdog halts it.
  const auto end = node_.At(lo_.steps, 0) + (twists_ ? node_.agent_timeout() + pose_period : Clock::duration::zero());
  auto next_pose = Clock::now(), next_read = NextReading(Clock::now());
  node_.EnterMission();
  last_twist_ = Clock::now();
  while (!StopRequested() && Clock::now() < end) {
    const auto next = std::min(next_pose, next_read);
    if (twists_) {
      TakeTwists(next);
      Watchdog();
      if (!moving_ && Clock::now() >= node_.At(lo_.steps, 0)) break;  // the mission is over and it stands
    } else {
      TakeGoals(next);
    }
    if (StopRequested()) break;
    robot_->AdvanceTo(MissionTime(next));
    if (next == next_read) {
      if (pty_) InjectFaults(node_.NextStep() - 1);
      Read(next);
      next_read = NextReading(next);
    } else {
      PublishPose(next);
      next_pose += pose_period;
    }
  }
  if (!report_.empty()) WriteReport(report_);
  std::cerr << "coplan-robot-sim " + std::to_string(id_) + ": " + std::to_string(goals_taken_ + twists_taken_) +
                   (twists_ ? " twists, " : " goals, ") + std::to_string(poses_) + " poses, " +
                   std::to_string(readings_) + " readings" +
                   (pty_ ? ", " + std::to_string(pty_->requests()) + " K30 requests" : std::string()) + "\n";
  return kExitOk;
}

void RobotSim::WriteReport(const std::string& path) const {
  nlohmann::ordered_json j = {{"id", id_},
                              {"ros2", twists_ != nullptr},
                              {"commands", goals_taken_ + twists_taken_},
                              {"mission_end_s", lo_.steps * lo_.ts_s},
                              {"step_s", lo_.ts_s},
                              {"agent_timeout_s", node_.agent_timeout().count() / 1000.0},
                              {"last_move_s", last_move_s_},
                              {"stopped_s", stopped_s_},
                              {"stop_reason", stop_reason_},
                              {"stop_wall_after_last_twist_s", stop_wall_after_last_twist_s_},
                              {"moving_at_exit", moving_ && !halted_}};
  std::ofstream f(path);
  f << j.dump(2) << "\n";
  if (!f) throw std::runtime_error("--report " + path + ": cannot write");
}

}  // namespace

int RunRobotSim(const NodeArgs& a, const RobotArgs& r) {
  RobotSim robot(a, r);
  return robot.Run();
}

}  // namespace coplan
