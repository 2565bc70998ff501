#include "coplan/map_wire.hpp"

namespace coplan {

wire::FieldMap ToWireMap(const MapperStage& stage, const std::string& units, int map_id, int step, long long stamp_ns) {
  const GridGeometry& g = stage.grid();
  wire::FieldMap m;
  m.map_id = map_id;
  m.step = step;
  m.stamp_ns = stamp_ns;
  m.nx = static_cast<uint32_t>(g.nx);
  m.ny = static_cast<uint32_t>(g.ny);
  m.x0_m = g.x0;
  m.y0_m = g.y0;
  m.dx_m = g.dx;
  m.dy_m = g.dy;
  m.units = units;
  m.values.assign(stage.map().begin(), stage.map().end());
  m.std_values.assign(stage.map_std().begin(), stage.map_std().end());
  return m;
}

}  // namespace coplan
