// coplan-robot-sim: the robot stack of one agent, simulated, for tests and demos. It
// drives a unicycle (unicycle.hpp) to the agent's latest MotionGoal, the goal acted on a
// controller lag after it arrived; publishes its Pose (with noise) at robot.pose_rate_hz and a
// SensorReading of the scenario's truth at its true position at the sensor's rate: once per
// mission step just before the step's start (robot.sensor_rate_hz = 0) or at a rate of its own.
// With --pty the readings are served as a K30 on a pseudo-terminal instead (k30_pty.hpp).
// Rates are of the wall clock (what a robot's drivers do); the robot's motion and the field are
// in mission time, which runs at runtime.rate times the wall clock.
#include "robot_node.hpp"

#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "coplan/agent_config.hpp"
#include "coplan/random.hpp"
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
  void PublishPose(Clock::time_point t);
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

void RobotSim::PublishPose(Clock::time_point t) {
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
  const auto end = node_.At(lo_.steps, 0);
  auto next_pose = Clock::now(), next_read = NextReading(Clock::now());
  node_.EnterMission();
  while (!StopRequested() && Clock::now() < end) {
    const auto next = std::min(next_pose, next_read);
    TakeGoals(next);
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
  std::cerr << "coplan-robot-sim " + std::to_string(id_) + ": " + std::to_string(goals_taken_) + " goals, " +
                   std::to_string(poses_) + " poses, " + std::to_string(readings_) + " readings" +
                   (pty_ ? ", " + std::to_string(pty_->requests()) + " K30 requests" : std::string()) + "\n";
  return kExitOk;
}

}  // namespace

int RunRobotSim(const NodeArgs& a, const RobotArgs& r) {
  RobotSim robot(a, r);
  return robot.Run();
}

}  // namespace coplan
