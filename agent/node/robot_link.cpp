#include "robot_link.hpp"

#include <atomic>
#include <cmath>
#include <iostream>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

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
}  // namespace

std::unique_ptr<RobotLink> RobotLink::Open(Node& node, int id) {
  const auto& ag = node.scenario().agent();
  const bool k30_threaded = ag.sensor() == "k30" && node.realtime();
  if (ag.sensor() != "topic" && !k30_threaded && ag.pose() != "topic" && ag.motion() != "topic") return nullptr;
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
}

RobotLink::~RobotLink() = default;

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
  if (poses_) {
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
  return n;
}

void RobotLink::PrintCounts() const {
  // One write per line: the mission's processes share the terminal.
  std::ostringstream o;
  o << "coplan-agent " << id_ << ": robot link: " << counts_.steps << " steps, " << counts_.invalid
    << " invalid measurements (reading missing " << counts_.reading_missing << ", stale " << counts_.reading_stale
    << "; pose missing " << counts_.pose_missing << ", stale " << counts_.pose_stale << "), "
    << counts_.refused_by_driver << " samples their driver marked invalid\n";
  if (k30_) o << "coplan-agent " << id_ << ": " << K30Port::Describe(k30_->counts()) << "\n";
  std::cerr << o.str();
}

}  // namespace coplan
