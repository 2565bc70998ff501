// A robot stack of your own for coplan-agent ID, in Fast DDS 2.9 C++ (docs/DEPLOYING.md, "Bringing your own
// robot"): it publishes its Pose at 20 Hz and a SensorReading at 4 Hz, and drives to each
// MotionGoal at the goal's speed. Build with the types fastddsgen generates from idl/coplan.idl.
//   external_robot ID X_M Y_M SECONDS     (start position: the agent's slot in its formation)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "coplanPubSubTypes.h"

using namespace eprosima::fastdds::dds;

int main(int argc, char** argv) {
  if (argc != 5) return 2;
  const int id = std::atoi(argv[1]), seconds = std::atoi(argv[4]);
  double x = std::atof(argv[2]), y = std::atof(argv[3]), gx = x, gy = y, speed = 0;
  DomainParticipant* p = DomainParticipantFactory::get_instance()->create_participant(0, PARTICIPANT_QOS_DEFAULT);
  TypeSupport pose_t(new coplan::msg::PosePubSubType), reading_t(new coplan::msg::SensorReadingPubSubType),
      goal_t(new coplan::msg::MotionGoalPubSubType);
  pose_t.register_type(p);
  reading_t.register_type(p);
  goal_t.register_type(p);
  // The QoS coplan uses (docs/DEPLOYING.md): Pose best effort, SensorReading reliable, both volatile;
  // MotionGoal reliable and transient-local, depth 1.
  DataWriterQos pose_q = DATAWRITER_QOS_DEFAULT, reading_q = DATAWRITER_QOS_DEFAULT;
  pose_q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
  reading_q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  DataReaderQos goal_q = DATAREADER_QOS_DEFAULT;
  goal_q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  goal_q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
  // In the agent's own partition, as coplan's agent and its robot talk.
  const std::string partition = "coplan.agent." + std::to_string(id);
  PublisherQos pub_q = PUBLISHER_QOS_DEFAULT;
  SubscriberQos sub_q = SUBSCRIBER_QOS_DEFAULT;
  pub_q.partition().push_back(partition.c_str());
  sub_q.partition().push_back(partition.c_str());
  Publisher* pub = p->create_publisher(pub_q);
  Subscriber* sub = p->create_subscriber(sub_q);
  DataWriter* pose_w =
      pub->create_datawriter(p->create_topic("coplan/Pose", pose_t.get_type_name(), TOPIC_QOS_DEFAULT), pose_q);
  DataWriter* reading_w = pub->create_datawriter(
      p->create_topic("coplan/SensorReading", reading_t.get_type_name(), TOPIC_QOS_DEFAULT), reading_q);
  DataReader* goal_r =
      sub->create_datareader(p->create_topic("coplan/MotionGoal", goal_t.get_type_name(), TOPIC_QOS_DEFAULT), goal_q);
  int goals = 0;
  const double dt = 0.05;  // 20 Hz
  for (int tick = 0; tick < seconds * 20; ++tick) {
    coplan::msg::MotionGoal g;
    SampleInfo info;
    while (goal_r->take_next_sample(&g, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data && g.agent_id() == id) gx = g.x_m(), gy = g.y_m(), speed = g.speed_limit_m_s(), ++goals;
    const double d = std::hypot(gx - x, gy - y), step = std::fmin(d, speed * dt);  // your controller here
    if (d > 0) x += step * (gx - x) / d, y += step * (gy - y) / d;
    const long long now =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
            .count();
    coplan::msg::Pose pose;
    pose.agent_id(id), pose.stamp_ns(now), pose.x_m(x), pose.y_m(y), pose.cov_xx(1e-4), pose.cov_yy(1e-4),
        pose.valid(true);
    pose_w->write(&pose);
    if (tick % 5 == 0) {  // your sensor here: ppm above the ambient
      coplan::msg::SensorReading r;
      r.agent_id(id), r.stamp_ns(now), r.value(500 * std::exp(-(x * x + y * y))), r.valid(true);
      reading_w->write(&r);
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(dt));
  }
  std::printf("external robot %d: %d goals, at (%.3f, %.3f)\n", id, goals, x, y);
  DomainParticipantFactory::get_instance()->delete_participant((p->delete_contained_entities(), p));
  return 0;
}
