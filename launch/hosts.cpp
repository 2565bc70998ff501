#include "hosts.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include <arpa/inet.h>

#include "coplan/process.hpp"

#include "processes.hpp"

namespace coplan {

std::map<std::string, Host> ReadHosts(const std::string& path, const std::vector<std::string>& needed) {
  std::ifstream in(path);
  if (!in) throw InputError("--netns " + path + ": cannot read the file");
  std::map<std::string, Host> hosts;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const std::string where = path + ":" + std::to_string(n) + ": ";
    line = line.substr(0, line.find('#'));
    std::istringstream ss(line);
    std::string role, netns, address, extra;
    int index = -1;
    if (!(ss >> role)) continue;  // blank or comment
    if (!(ss >> index >> netns >> address) || (ss >> extra))
      throw InputError(where + "expected 'ROLE INDEX NETNS ADDRESS', got '" + line + "'");
    Role r;
    if (!ParseRole(role, &r)) throw InputError(where + "unknown role '" + role + "' (" + KnownRoles() + ")");
    if (netns.find('/') != std::string::npos || netns == "." || netns == "..")
      throw InputError(where + "'" + netns + "' is not a network namespace name");
    in_addr a;
    if (inet_pton(AF_INET, address.c_str(), &a) != 1)
      throw InputError(where + "'" + address + "' is not an IPv4 address");
    if (!hosts.emplace(HostKey(r, index), Host{netns, address}).second)
      throw InputError(where + "a second line for " + HostKey(r, index));
  }
  for (const auto& k : needed)
    if (!hosts.count(k)) throw InputError("--netns " + path + ": no line for '" + k + "', a process of this scenario");
  return hosts;
}

// --netns: the hosts file's namespaces, each opened once (checked before anything starts).
std::map<std::string, int> OpenNamespaces(const std::string& file, const std::map<std::string, Host>& hosts) {
  std::map<std::string, int> fds;
  for (const auto& [key, h] : hosts) {
    if (fds.count(h.netns)) continue;
    const std::string p = "/run/netns/" + h.netns;
    const int fd = open(p.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
      for (const auto& [name, open_fd] : fds) close(open_fd);
      throw InputError("--netns " + file + ": network namespace '" + h.netns + "' (" + p +
                       "): " + std::strerror(errno));
    }
    fds[h.netns] = fd;
  }
  return fds;
}

}  // namespace coplan
