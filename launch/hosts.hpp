// The multi-host rehearsal's hosts: one network namespace and address per process.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "roles.hpp"

namespace coplan {

// One process's host in a multi-host rehearsal: the named network namespace it runs in and the
// IPv4 address DDS binds to there.
struct Host {
  std::string netns, address;
};
// Reads a hosts file: one line per process, "ROLE INDEX NETNS ADDRESS" (ROLE agent, fusion, planner,
// mapper or robot-sim; INDEX the agent id or the formation, 0 for the mapper); '#' starts a comment.
// Throws InputError naming file:line on a bad line, a duplicate, or a process of the scenario
// (needed: their HostKey) that has no line.
std::map<std::string, Host> ReadHosts(const std::string& path, const std::vector<std::string>& needed);
// --netns: the hosts file's namespaces, each opened once (checked before anything starts);
// namespace name -> open fd.
std::map<std::string, int> OpenNamespaces(const std::string& file, const std::map<std::string, Host>& hosts);

}  // namespace coplan
