// Helpers of the fuzz targets (docs/HARDENING.md, "Fuzzing"): inputs written to a private temporary
// directory for the loaders that read files, and a probe of a loaded field at many points.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>

#include "coplan/field_source.hpp"

namespace coplan::fuzz {

// A directory of this process, removed at exit.
inline const std::string& TempDir() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/coplan-fuzz-XXXXXX";
    if (!mkdtemp(tmpl)) std::abort();
    static std::string d = tmpl;
    std::atexit([] { std::system(("rm -rf '" + d + "'").c_str()); });
    return d;
  }();
  return dir;
}

// Writes bytes to TempDir()/name and returns the path.
inline std::string WriteFile(const std::string& name, const void* data, size_t size) {
  const std::string path = TempDir() + "/" + name;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

// Splits "a<sep>b" at the first sep (b empty when absent).
inline void Split(const std::string& in, const std::string& sep, std::string* a, std::string* b) {
  const size_t at = in.find(sep);
  *a = in.substr(0, at);
  *b = at == std::string::npos ? std::string() : in.substr(at + sep.size());
}

// Samples a loaded field on a 7 x 7 lattice over [x0, x1] x [y0, y1] at three times in
// [0, t1]; a loaded field must give finite numbers everywhere (abort otherwise: a finding).
inline void ProbeField(FieldSource* f, double x0, double x1, double y0, double y1, double t1) {
  for (double ft : {0.0, 0.5, 1.0}) {
    f->Prepare(ft * t1);
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 7; ++i) {
        const FieldSample s = f->Sample(x0 + (x1 - x0) * i / 6.0, y0 + (y1 - y0) * j / 6.0, ft * t1);
        if (!std::isfinite(s.z) || !std::isfinite(s.zx) || !std::isfinite(s.zy) || !std::isfinite(s.zxx) ||
            !std::isfinite(s.zyy)) {
          std::fprintf(stderr, "non-finite field sample at (%g, %g, %g)\n", x0 + (x1 - x0) * i / 6.0,
                       y0 + (y1 - y0) * j / 6.0, ft * t1);
          std::abort();
        }
      }
  }
}

}  // namespace coplan::fuzz
