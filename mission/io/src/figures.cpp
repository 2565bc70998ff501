#include "coplan/figures.hpp"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <unistd.h>

#include <sys/wait.h>

namespace coplan {

void WriteFigures(const std::string& dir, bool quiet) {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("figures: cannot locate coplan-figures");
  buf[n] = 0;
  const std::string tool = (std::filesystem::path(buf).parent_path() / "coplan-figures").string();
  const std::string cmd = "'" + tool + "' '" + dir + "'" + (quiet ? " > /dev/null" : "");
  const int rc = std::system(cmd.c_str());
  if (!WIFEXITED(rc) || WEXITSTATUS(rc) != 0) throw std::runtime_error("figures: " + tool + " failed on " + dir);
}

}  // namespace coplan
