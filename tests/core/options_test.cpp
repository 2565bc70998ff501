// Every core refuses invalid options in its constructor (std::invalid_argument naming the core
// and the reason), so a caller that skipped the scenario's validation cannot run on them; the
// defaults are valid.
#include <functional>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "coplan/closed_loop.hpp"

namespace coplan {
namespace {

void ExpectRefused(const std::function<void()>& make, const std::string& needle) {
  try {
    make();
    ADD_FAILURE() << "accepted; expected a refusal naming '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Options, EveryCoreRefusesInvalidOptionsInItsConstructor) {
  {
    CooperativeKfOptions o;
    EXPECT_NO_THROW(CooperativeKf{o});
    o.sensor_noise_std = 0;
    ExpectRefused([&] { CooperativeKf kf(o); }, "cooperative KF: sensor noise std must be > 0");
  }
  {
    RlsOptions o;
    EXPECT_NO_THROW(Rls({Term::kLap}, o));
    o.forgetting = 0;
    ExpectRefused([&] { Rls r({Term::kLap}, o); }, "RLS: forgetting must be in (0, 1]");
  }
  {
    ObserverOptions o;
    EXPECT_NO_THROW(GlobalObserver{o});
    o.gain = 1.5;
    ExpectRefused([&] { GlobalObserver g(o); }, "global observer: ");
  }
  {
    PlannerOptions o;
    EXPECT_NO_THROW(Planner{o});
    o.gain_x = -1;
    ExpectRefused([&] { Planner p(o); }, "planner: gains must be >= 0");
  }
  {
    EnsembleOptions o;
    o.members = 8;
    EXPECT_NO_THROW(EnsembleEstimator{o});
    o.members = 2;
    ExpectRefused([&] { EnsembleEstimator e(o); }, "ensemble: members must be >= 4");
    o.members = 100000;  // x 36 x 36 nodes: above the memory cap
    ExpectRefused([&] { EnsembleEstimator e(o); }, "members x grid nodes");
  }
}

TEST(Options, TheClosedLoopRefusesInvalidMissionOptions) {
  LoopOptions o;
  o.formations.push_back({});
  o.formations.back().offsets = {{0.1, 0}, {-0.1, 0}, {0, 0.1}, {0, -0.1}};
  o.steps = 1;
  o.planner.gain_y = -1;  // caught by the mission's check of its planner options
  ExpectRefused([&] { ClosedLoop loop(o, nullptr, nullptr); }, "mission options: planner: gains must be >= 0");
  o.planner.gain_y = 0;
  o.formations.clear();
  ExpectRefused([&] { ClosedLoop loop(o, nullptr, nullptr); }, "mission options: at least one formation is needed");
}

}  // namespace
}  // namespace coplan
