#include <filesystem>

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
