#include "robot_link.hpp"

#include <atomic>
#include <cmath>
#include <iostream>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "coplan/agent_config.hpp"
#include "coplan/k30_port.hpp"

namespace coplan {

// agent.sensor = k30 in real time: the K30 is asked every agent.k30.period_s in a thread, so a
// silent sensor (each request waits agent.k30.timeout_s) never holds up the agent's step; each
// valid reply is a reading stamped with its arrival, less agent.k30.baseline_ppm.
class K30Poller {
 public:
  explicit K30Poller(const config::Agent& cfg)
      : port_(cfg.k30().device(), std::chrono::milliseconds(static_cast<long long>(1000 * cfg.k30().timeout_s()))),
        period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(cfg.k30().period_s()))),
        baseline_(cfg.k30().baseline_ppm()),
        thread_([this] { Loop(); }) {}
  ~K30Poller() {
    stop_ = true;
    thread_.join();
  }
  // The readings since the last call (time order).
  std::vector<std::pair<long long, double>> Take() {
    std::lock_guard<std::mutex> g(mu_);
    return std::move(got_);
  }
  K30Port::Counts counts() {
    std::lock_guard<std::mutex> g(mu_);
    return counts_;
  }

 private:
  void Loop() {
    auto next = std::chrono::steady_clock::now();
    while (!stop_ && !StopRequested()) {
      uint16_t ppm = 0;
      const bool ok = port_.Read(&ppm);
      const long long ns =
          std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
              .count();
      {
        std::lock_guard<std::mutex> g(mu_);
        if (ok) got_.emplace_back(ns, static_cast<double>(ppm) - baseline_);
        counts_ = port_.counts();
      }
      next += period_;
      const auto now = std::chrono::steady_clock::now();
      if (next < now) next = now;  // a timeout took longer than the period: ask again at once
      while (!stop_ && std::chrono::steady_clock::now() < next)
        std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
            next - std::chrono::steady_clock::now(), std::chrono::milliseconds(20)));
    }
  }
  K30Port port_;
  const std::chrono::steady_clock::duration period_;
  const double baseline_;
  std::mutex mu_;
  std::vector<std::pair<long long, double>> got_;
  K30Port::Counts counts_;
  std::atomic<bool> stop_{false};
  std::thread thread_;  // last: started once the rest is built
};

namespace {
// Samples are kept this long before the newest (at least agent.max_age_s): enough to bracket a
// reading's instant with poses.
constexpr double kKeepS = 5.0;
// The tracking controller slows down within this share of a step's travel of its target, so the
// robot is there well before the next step (at a whole step it covers 63 % of the way a step:
// the formation trails its waypoints).
constexpr double kTrackingHorizonSteps = 0.25;
}  // namespace

std::unique_ptr<RobotLink> RobotLink::Open(Node& node, int id) {
  const auto& ag = node.scenario().agent();
  const bool k30_threaded = ag.sensor() == "k30" && node.realtime();
  auto linked = [](const std::string& seam) { return seam == "topic" || seam.rfind("ros2_", 0) == 0; };
  if (!linked(ag.sensor()) && !k30_threaded && !linked(ag.pose()) && !linked(ag.motion())) return nullptr;
  return std::make_unique<RobotLink>(node, id);
}

RobotLink::RobotLink(Node& node, int id)
    : node_(node),
      id_(id),
      cfg_(node.scenario().agent()),
      epoch_ns_(static_cast<double>(node.Stamp(0))),
      aligner_(cfg_.max_age_s(), std::max(kKeepS, cfg_.max_age_s())) {
  const std::vector<std::string> mine = {AgentPartition(id)};  // its robot's only (qos.hpp)
  if (cfg_.sensor() == "topic") readings_ = node.dds().CreateReader<wire::SensorReading>(nullptr, mine);
  if (cfg_.sensor() == "k30") k30_ = std::make_unique<K30Poller>(cfg_);
  if (cfg_.pose() == "topic") poses_ = node.dds().CreateReader<wire::Pose>(nullptr, mine);
  if (cfg_.motion() == "topic") goals_ = node.dds().CreateWriter<wire::MotionGoal>(mine);
  OpenRos2();
}

RobotLink::~RobotLink() {
  Stop();
  odom_.reset();  // no callback from here on
}

double RobotLink::Seconds(long long ns) const { return (static_cast<double>(ns) - epoch_ns_) * 1e-9; }

void RobotLink::Drain() {
  if (readings_) {
    wire::SensorReading r;
    while (readings_->TakeIf(&r, std::chrono::milliseconds(0),
                             [&](const wire::SensorReading& x) { return x.agent_id == id_; })) {
      if (r.valid && std::isfinite(r.value)) aligner_.AddReading({Seconds(r.stamp_ns), r.value});
      else ++counts_.refused_by_driver;
    }
    readings_->Discard([&](const wire::SensorReading& x) { return x.agent_id != id_; });
  }
  if (k30_)
    for (const auto& [ns, v] : k30_->Take()) aligner_.AddReading({Seconds(ns), v});
  if (poses_) {
    wire::Pose p;
    while (poses_->TakeIf(&p, std::chrono::milliseconds(0), [&](const wire::Pose& x) { return x.agent_id == id_; })) {
      const double sd = PoseStdM(p.cov_xx, p.cov_xy, p.cov_yy);  // NaN: not a covariance
      if (p.valid && std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(sd))
        aligner_.AddPose({Seconds(p.stamp_ns), p.x_m, p.y_m, sd});
      else ++counts_.refused_by_driver;
    }
    poses_->Discard([&](const wire::Pose& x) { return x.agent_id != id_; });
  }
  DrainRos2();
}

// ---- the ROS 2 seams ------------------------------------------------------------------------
void RobotLink::OpenRos2() {
  const auto& r = cfg_.ros2();
  const Ros2RobotTopics topics = Ros2TopicsOf(cfg_, id_);
  odom_topic_ = topics.odom;
  gas_topic_ = topics.gas;
  cmd_topic_ = topics.cmd_vel;
  const MissionLayout& lo = node_.layout();
  const AgentRef me = AgentSlot(lo, id_);
  if (r.odom_frame() == "start") odom_origin_ = InitialPositions(lo.formations[me.formation])[me.slot];
  odom_yaw_ = r.odom_yaw_rad();
  gas_units_ = wire::GasUnitsOf(node_.scenario().output().units());
  limits_.max_speed_m_s = lo.agent_speed_m_s;
  limits_.max_turn_rad_s = r.max_turn_rad_s();
  limits_.heading_gain_1_s = r.heading_gain_1_s();
  limits_.horizon_s = kTrackingHorizonSteps * lo.ts_s;
  last_goal_ = std::chrono::steady_clock::now();
  if (cfg_.sensor() == "ros2_gas") gas_ = node_.dds().CreateStdReader<wire::GasSensor>(gas_topic_);
  if (cfg_.motion() == "ros2_twist") cmd_ = node_.dds().CreateStdWriter<wire::Twist>(cmd_topic_);
  if (cfg_.pose() == "ros2_odometry")
    odom_ = node_.dds().CreateStdReader<wire::Odometry>(
        odom_topic_,
        cmd_ ? std::function<void(const wire::Odometry&)>([this](const wire::Odometry& o) { Steer(o); }) : nullptr);
}

bool RobotLink::InDomain(const wire::Odometry& o, Eigen::Vector2d* pos, double* heading, double* sd) const {
  const double c = std::cos(odom_yaw_), s = std::sin(odom_yaw_);
  *pos = odom_origin_ + Eigen::Vector2d(c * o.pose.x - s * o.pose.y, s * o.pose.x + c * o.pose.y);
  *heading = YawOf(o.pose.qx, o.pose.qy, o.pose.qz, o.pose.qw) + odom_yaw_;
  // The position's std is the larger of its covariance's axes: a rotation keeps it.
  *sd = PoseStdM(o.pose_covariance[0], o.pose_covariance[1], o.pose_covariance[7]);
  return pos->allFinite() && std::isfinite(*heading) && std::isfinite(*sd);
}

void RobotLink::Steer(const wire::Odometry& o) {
  Eigen::Vector2d p;
  double heading = 0, sd = 0;
  const bool ok = InDomain(o, &p, &heading, &sd);
  std::lock_guard<std::mutex> g(steer_mu_);
  if (stopped_) return;
  wire::Twist t;  // zero unless there is a target to steer to and the odometry is usable
  const bool silent = std::chrono::steady_clock::now() - last_goal_ > node_.agent_timeout();
  if (silent && !silent_said_) {
    silent_said_ = true;
    std::cerr << "coplan-agent " << id_ << ": no waypoint for " << node_.agent_timeout().count()
              << " ms: stopping the robot (zero Twist on " << cmd_topic_ << ") until one comes\n";
  }
  if (ok && has_target_ && !silent) {
    const TwistCommand c = TrackTarget(p, heading, target_, limits_);
    t.vx = c.v_m_s;
    t.wz = c.w_rad_s;
  }
  cmd_->Write(t);
  ++twists_;
}

void RobotLink::Stop() {
  if (!cmd_) return;
  std::lock_guard<std::mutex> g(steer_mu_);
  if (stopped_) return;
  stopped_ = true;
  cmd_->Write(wire::Twist{});
  cmd_->WaitForAcks(std::chrono::seconds(1));
}

void RobotLink::DrainRos2() {
  if (gas_) {
    wire::GasSensor r;
    while (gas_->Take(&r, std::chrono::milliseconds(0))) {
      if (r.raw_units != gas_units_) {
        if (IsPowerOfTen(++counts_.refused_units))
          std::cerr << "coplan-agent " << id_ << ": a GasSensor reading on " << gas_topic_ << " in "
                    << wire::GasUnitsName(r.raw_units) << ", not the scenario's " << wire::GasUnitsName(gas_units_)
                    << " (output.units = " << node_.scenario().output().units() << "): refused; "
                    << counts_.refused_units << " so far\n";
      } else if (std::isfinite(r.raw)) {
        aligner_.AddReading({Seconds(wire::FromRos2Time(r.stamp)), r.raw});
      } else {
        ++counts_.refused_by_driver;
      }
    }
  }
  if (odom_) {
    wire::Odometry o;
    while (odom_->Take(&o, std::chrono::milliseconds(0))) {
      Eigen::Vector2d p;
      double heading = 0, sd = 0;
      if (InDomain(o, &p, &heading, &sd)) aligner_.AddPose({Seconds(wire::FromRos2Time(o.stamp)), p.x(), p.y(), sd});
      else ++counts_.refused_by_driver;
    }
  }
}

RobotLink::Sample RobotLink::At(int k, const std::function<double(const Eigen::Vector2d&)>& simulated,
                                const Eigen::Vector2d& fallback) {
  Drain();
  ++counts_.steps;
  const long long t_ns = node_.Stamp(k);
  Sample s;
  s.pos = fallback;
  s.stamp_ns = t_ns;
  double t = Seconds(t_ns);
  SampleVerdict reading = SampleVerdict::kOk;
  if (!simulated_sensor()) {
    double v = 0, at = t;
    reading = aligner_.ReadingAt(t, &v, &at);
    if (reading == SampleVerdict::kOk) {
      t = at;  // the reading's own instant: where the sensor was when it sampled
      s.value = v;
      s.stamp_ns = static_cast<long long>(std::llround(epoch_ns_ + t * 1e9));
    }
  }
  SampleVerdict pose = SampleVerdict::kOk;
  if (pose_from_robot()) {
    double x = 0, y = 0;
    pose = aligner_.PoseAt(t, &x, &y, &s.pos_std_m);
    if (pose == SampleVerdict::kOk) s.pos = Eigen::Vector2d(x, y);
    else if (aligner_.LatestPose(&x, &y)) s.pos = Eigen::Vector2d(x, y);  // reported, not used: the reading is invalid
  }
  if (simulated_sensor()) s.value = simulated(s.pos);  // one draw per step, whatever the pose's verdict
  counts_.reading_missing += reading == SampleVerdict::kNoSample;
  counts_.reading_stale += reading == SampleVerdict::kStale;
  counts_.pose_missing += pose == SampleVerdict::kNoSample;
  counts_.pose_stale += pose == SampleVerdict::kStale;
  s.valid = reading == SampleVerdict::kOk && pose == SampleVerdict::kOk && std::isfinite(s.value);
  if (!s.valid) {
    s.value = std::numeric_limits<double>::quiet_NaN();
    if (IsPowerOfTen(++counts_.invalid))
      std::cerr << "coplan-agent " << id_ << ": step " << k << ": reading " << VerdictName(reading) << ", pose "
                << VerdictName(pose) << " (agent.max_age_s " << cfg_.max_age_s() << "): an invalid measurement; "
                << counts_.invalid << " so far\n";
  }
  return s;
}

void RobotLink::Goal(int step, const Eigen::Vector2d& target, double speed_limit_m_s) {
  if (cmd_) {
    std::lock_guard<std::mutex> g(steer_mu_);
    target_ = target;
    limits_.max_speed_m_s = speed_limit_m_s;
    has_target_ = true;
    last_goal_ = std::chrono::steady_clock::now();
    return;
  }
  wire::MotionGoal g;
  g.agent_id = id_;
  g.step = step;
  g.stamp_ns = node_.Stamp(std::max(0, step - 1));
  g.x_m = target.x();
  g.y_m = target.y();
  g.speed_limit_m_s = speed_limit_m_s;
  goals_->Write(g);
}

std::vector<PeerNeed> RobotLink::Needs() {
  std::vector<PeerNeed> n;
  if (readings_) n.push_back(Need("SensorReading writers (the robot's sensor driver)", *readings_, 1));
  if (poses_) n.push_back(Need("Pose writers (the robot's localisation)", *poses_, 1));
  if (goals_) n.push_back(Need("MotionGoal readers (the robot's controller)", *goals_, 1));
  if (gas_) n.push_back(Need("GasSensor writers on " + gas_topic_ + " (the robot's gas sensor driver)", *gas_, 1));
  if (odom_) n.push_back(Need("Odometry writers on " + odom_topic_ + " (the robot's odometry)", *odom_, 1));
  if (cmd_) n.push_back(Need("Twist readers on " + cmd_topic_ + " (the robot's base)", *cmd_, 1));
  return n;
}

void RobotLink::PrintCounts() const {
  // One write per line: the mission's processes share the terminal.
  std::ostringstream o;
  o << "coplan-agent " << id_ << ": robot link: " << counts_.steps << " steps, " << counts_.invalid
    << " invalid measurements (reading missing " << counts_.reading_missing << ", stale " << counts_.reading_stale
    << "; pose missing " << counts_.pose_missing << ", stale " << counts_.pose_stale << "), "
    << counts_.refused_by_driver << " samples their driver marked invalid";
  if (gas_) o << ", " << counts_.refused_units << " GasSensor readings in other units";
  if (cmd_) o << ", " << twists_ << " Twists sent";
  o << "\n";
  if (k30_) o << "coplan-agent " << id_ << ": " << K30Port::Describe(k30_->counts()) << "\n";
  std::cerr << o.str();
}

}  // namespace coplan
