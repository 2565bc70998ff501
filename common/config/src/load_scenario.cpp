#include <cstdio>
#include <filesystem>

#include <sys/stat.h>

#include "coplan/scenario.hpp"

namespace coplan {

namespace {
// A data file named in the scenario is relative to the scenario file's folder.
template <class Get, class Set>
void Relative(const std::filesystem::path& dir, Get get, Set set) {
  const std::string p = get();
  if (!p.empty() && std::filesystem::path(p).is_relative()) set((dir / p).lexically_normal().string());
}
}  // namespace

void RequireReadableFile(const std::string& path, double max_bytes, const std::string& what) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw ConfigError(path + ": cannot open (" + what + ")");
  if (!S_ISREG(st.st_mode))
    throw ConfigError(path + ": not a regular file (" + what + "): a device, a directory or a pipe is not read");
  if (static_cast<double>(st.st_size) > max_bytes) {
    char b[200];
    std::snprintf(b, sizeof b, ": %.0f MiB, more than the %.0f MiB a file of %s may have", st.st_size / 1048576.0,
                  max_bytes / 1048576.0, what.c_str());
    throw ConfigError(path + b);
  }
}

config::Scenario LoadScenarioChecked(const std::string& path, const std::vector<std::string>& overrides) {
  config::Scenario s = LoadScenarioFile(path);
  for (const auto& o : overrides) ApplyOverride(&s, o);
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  auto* sg = s.mutable_field()->mutable_sensor_grid();
  Relative(
      dir, [&] { return sg->csv(); }, [&](const std::string& v) { sg->set_csv(v); });
  Relative(
      dir, [&] { return sg->baseline_csv(); }, [&](const std::string& v) { sg->set_baseline_csv(v); });
  auto* ncf = s.mutable_field()->mutable_netcdf();
  Relative(
      dir, [&] { return ncf->path(); }, [&](const std::string& v) { ncf->set_path(v); });
  auto* rt = s.mutable_runtime();
  Relative(
      dir, [&] { return rt->security(); }, [&](const std::string& v) { rt->set_security(v); });
  CheckSchema(s);
  return s;
}

}  // namespace coplan
