#pragma once
#include <string>

#include "coplan/node_cli.hpp"

namespace coplan {
struct TopicArgs {
  TransportCli transport;
  std::string topic, json;
  int count = 0;           // echo: stop after N samples (0 = until interrupted or timeout)
  double timeout_s = 0;    // echo: give up after this long (0 = never); pub: wait for readers
  int wait_readers = 1;    // pub: matched readers to wait for before writing
  double duration_s = 2;   // list: how long to listen
  int expect = 0;          // list: stop early once this many topics are known
  std::string file;        // record, play: the MCAP file
  double record_s = 0;     // record: stop after this long (0: until interrupted)
  std::string ready_file;  // record: created once the readers exist
  std::string topics;      // play: the topics to play, comma-separated (empty: every mission topic)
  double rate = 1;         // play: the recording's pace times this (0: as fast as possible)
};
int TopicEcho(const TopicArgs& a);
int TopicPub(const TopicArgs& a);
int TopicList(const TopicArgs& a);
int TopicRecord(const TopicArgs& a);
int TopicPlay(const TopicArgs& a);
// The partitions a sample is written in (qos.hpp): its formation's for a Waypoint, its agent's
// for the robot topics, its sender's for the kinds that name one, none for the others.
// InputError on an id that has no partition.
std::vector<std::string> SenderPartition(int sender, const char* topic);
template <class T>
std::vector<std::string> WritePartitions(const T& s) {
  if constexpr (wire::NamesSender<T>::value) return SenderPartition(wire::SenderOf(s), wire::Traits<T>::topic);
  else return {};
}
std::vector<std::string> WritePartitions(const wire::SensorReading& s);
std::vector<std::string> WritePartitions(const wire::Pose& s);
std::vector<std::string> WritePartitions(const wire::MotionGoal& s);
std::vector<std::string> WritePartitions(const wire::Waypoint& w);
}  // namespace coplan
