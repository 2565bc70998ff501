#include "coplan/gridded_field.hpp"

#include "coplan/invalid.hpp"
#include "coplan/time_interp.hpp"

namespace coplan {

bool GriddedFieldOptions::IsValid(std::string* error) const {
  std::string e;
  if (!grid.IsValid(&e)) return Invalid(error, e);
  if (times.empty() || times.size() != snapshots.size()) return Invalid(error, "need one snapshot per time");
  for (size_t i = 1; i < times.size(); ++i)
    if (!(times[i] > times[i - 1])) return Invalid(error, "times must increase (index " + std::to_string(i) + ")");
  for (const auto& s : snapshots)
    if (s.size() != static_cast<size_t>(grid.size())) return Invalid(error, "a snapshot does not match the grid");
  return true;
}

GriddedField::GriddedField(GriddedFieldOptions o)
    : o_(std::move(o)), splines_(o_.times.size()), fitted_(o_.times.size(), false) {}

const BSpline2D& GriddedField::Spline(size_t n) {
  if (!fitted_[n]) {
    splines_[n].Fit(o_.grid, o_.snapshots[n]);
    fitted_[n] = true;
  }
  return splines_[n];
}

FieldSample GriddedField::Sample(double x, double y, double t) {
  return HermiteInTime(o_.times, t, [&](size_t n) { return Spline(n).Eval(x, y); });
}

}  // namespace coplan
