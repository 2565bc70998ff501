// A truth field given as gridded snapshots z(time, y, x) (e.g. read from NetCDF): natural cubic
// B-spline (C2) in space per snapshot, cubic Hermite in time between snapshots.
#pragma once
#include <string>
#include <vector>

#include "coplan/field_source.hpp"

namespace coplan {

struct GriddedFieldOptions {
  GridGeometry grid;
  std::vector<double> times;                   // increasing, s
  std::vector<std::vector<double>> snapshots;  // one grid.size() vector per time, row-major (j*nx + i)
  double ambient = 0.0;
  bool IsValid(std::string* error) const;
};

class GriddedField : public FieldSource {
 public:
  explicit GriddedField(GriddedFieldOptions o);
  FieldSample Sample(double x, double y, double t) override;
  double ambient() const override { return o_.ambient; }

 private:
  const BSpline2D& Spline(size_t n);
  GriddedFieldOptions o_;
  std::vector<BSpline2D> splines_;
  std::vector<bool> fitted_;
};

}  // namespace coplan
