#pragma once
#include <string>

#include "coplan/node_cli.hpp"

namespace coplan {
struct TopicArgs {
  TransportCli transport;
  std::string topic, json;
  int count = 0;          // echo: stop after N samples (0 = until interrupted or timeout)
  double timeout_s = 0;   // echo: give up after this long (0 = never); pub: wait for readers
  int wait_readers = 1;   // pub: matched readers to wait for before writing
  double duration_s = 2;  // list: how long to listen
  int expect = 0;         // list: stop early once this many topics are known
};
int TopicEcho(const TopicArgs& a);
int TopicPub(const TopicArgs& a);
int TopicList(const TopicArgs& a);
}  // namespace coplan
