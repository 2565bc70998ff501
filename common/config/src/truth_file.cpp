#include "coplan/truth_file.hpp"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <unistd.h>
#include <vector>

#include <sys/mman.h>
#include <sys/stat.h>

#include "coplan/field_config.hpp"
#include "coplan/process.hpp"
#include "coplan/scenario.hpp"

namespace coplan {
namespace {

constexpr char kMagic[8] = {'C', 'P', 'L', 'T', 'R', 'U', 'T', 'H'};
constexpr uint32_t kVersion = 2;  // 2: the further sources and the wind, as one digest

// The options a truth is made from, in file order, with their names for the refusal message.
struct NamedOption {
  const char* name;
  double value;
};
// FNV-1a over the bits of the further sources and the wind changes, kept as a double's bits (the
// header is compared bit for bit): lists of any length in one option.
double ListsDigest(const PdeFieldOptions& o) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&](double v) {
    uint64_t b = 0;
    std::memcpy(&b, &v, sizeof b);
    for (int i = 0; i < 8; ++i) h = (h ^ ((b >> (8 * i)) & 0xffu)) * 1099511628211ull;
  };
  for (const ContinuousSource& q : o.more_sources)
    for (double v : {q.rate_per_s, q.x_m, q.y_m, q.sigma_m, q.t_start_s, q.t_end_s}) mix(v);
  mix(static_cast<double>(o.more_sources.size()));
  for (const VelocityChange& w : o.wind)
    for (double v : {w.t_s, w.vx_m_s, w.vy_m_s}) mix(v);
  mix(static_cast<double>(o.wind.size()));
  double d = 0;
  std::memcpy(&d, &h, sizeof d);
  return d;
}

std::vector<NamedOption> Fingerprint(const PdeFieldOptions& o) {
  return {{"domain.lx_m", o.lx_m},
          {"domain.ly_m", o.ly_m},
          {"field.diffusivity_m2_s", o.diffusivity_m2_s},
          {"field.vx_m_s", o.vx_m_s},
          {"field.vy_m_s", o.vy_m_s},
          {"field.decay_1_s", o.decay_1_s},
          {"field.ambient", o.ambient},
          {"field.release.amplitude", o.release_amplitude},
          {"field.release.x_m", o.release_x_m},
          {"field.release.y_m", o.release_y_m},
          {"field.release.sigma_m", o.release_sigma_m},
          {"field.source.rate_per_s", o.source.rate_per_s},
          {"field.source.x_m", o.source.x_m},
          {"field.source.y_m", o.source.y_m},
          {"field.source.sigma_m", o.source.sigma_m},
          {"field.source.t_start_s", o.source.t_start_s},
          {"field.source.t_end_s", o.source.t_end_s},
          {"time.ts_s", o.output_dt_s},
          {"field.safety", o.safety},
          {"field.sources[] and field.wind[] (their digest)", ListsDigest(o)}};
}

struct Header {
  char magic[8];
  uint32_t version;
  int32_t nx, ny, count, substeps;
  uint32_t n_options;
  double options[48];
};
static_assert(sizeof(Header) <= kTruthHeaderBytes, "the header must fit its reserved bytes");

Header MakeHeader(const PdeFieldOptions& o, int count, int substeps) {
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.version = kVersion;
  h.nx = o.nx;
  h.ny = o.ny;
  h.count = count;
  h.substeps = substeps;
  const auto fp = Fingerprint(o);
  h.n_options = static_cast<uint32_t>(fp.size());
  for (size_t i = 0; i < fp.size(); ++i) h.options[i] = fp[i].value;
  return h;
}

std::string Num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// Why a file's header does not belong to this scenario's truth ("" when it does).
std::string Mismatch(const Header& file, const Header& want) {
  if (std::memcmp(file.magic, kMagic, sizeof kMagic) != 0) return "not a coplan truth file (no CPLTRUTH header)";
  if (file.version != kVersion)
    return "truth file version " + std::to_string(file.version) + ", this build reads " + std::to_string(kVersion);
  if (file.nx != want.nx || file.ny != want.ny)
    return "written for a " + std::to_string(file.nx) + " x " + std::to_string(file.ny) +
           " grid, field.nx x field.ny is " + std::to_string(want.nx) + " x " + std::to_string(want.ny);
  if (file.count < 1) return "holds no frame";
  const auto names = Fingerprint(PdeFieldOptions{});
  if (file.n_options != want.n_options) return "written for another set of truth options";
  for (uint32_t i = 0; i < want.n_options; ++i)
    if (std::memcmp(&file.options[i], &want.options[i], sizeof(double)) != 0)
      return std::string("written for another truth: ") + names[i].name + " is " + Num(file.options[i]) + " there, " +
             Num(want.options[i]) + " in this scenario";
  if (file.substeps != want.substeps)
    return "written with " + std::to_string(file.substeps) + " sub-steps per step, this build takes " +
           std::to_string(want.substeps);
  return "";
}

void RequireSimulated(const config::Scenario& s, const std::string& what) {
  if (s.field().kind() != "pde")
    throw ConfigError(what + ": field.kind is '" + s.field().kind() +
                      "'; only a simulated truth (pde) is shared through a file");
  if (!FiniteDifferenceTruth(s))
    throw ConfigError(what + ": this pde truth is solved exactly (field.solver '" + s.field().solver() +
                      "'); only a finite-difference truth is shared through a file");
}

}  // namespace

namespace {

// The header and frames 0..count-1 into f; false (errno set) when a write fails, throws
// std::runtime_error("truth file <what>: cancelled") when `cancelled` says so.
bool WriteFrames(const config::Scenario& s, int count, FILE* f, const std::string& what,
                 const std::function<bool()>& cancelled) {
  const PdeFieldOptions o = PdeOptions(s);
  PdeField truth(o);
  std::vector<char> head(kTruthHeaderBytes, 0);
  const Header h = MakeHeader(o, count, o.Substeps());
  std::memcpy(head.data(), &h, sizeof h);
  if (std::fwrite(head.data(), 1, head.size(), f) != head.size()) return false;
  std::vector<double> frame(PdeFrames::FrameSize(o.nx, o.ny));
  for (int n = 0; n < count; ++n) {
    if (cancelled && cancelled()) throw std::runtime_error("truth file " + what + ": cancelled");
    truth.WriteFrame(n, frame.data());
    if (std::fwrite(frame.data(), sizeof(double), frame.size(), f) != frame.size()) return false;
  }
  return true;
}

}  // namespace

void WriteTruthFile(const config::Scenario& s, int count, const std::string& path,
                    const std::function<bool()>& cancelled) {
  RequireSimulated(s, "truth file " + path);
  const std::string part = path + ".part";
  errno = 0;
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(part.c_str(), "wb"), &std::fclose);
  auto fail = [&](const char* what) {
    const std::string why = std::string(what) + (errno != 0 ? std::string(": ") + std::strerror(errno) : "");
    f.reset();
    std::remove(part.c_str());
    throw std::runtime_error("truth file " + part + ": " + why);
  };
  if (!f) fail("cannot create");
  try {
    if (!WriteFrames(s, count, f.get(), part, cancelled)) fail("cannot write");
  } catch (const std::runtime_error&) {
    f.reset();
    std::remove(part.c_str());
    throw;
  }
  if (std::fclose(f.release()) != 0) {
    std::remove(part.c_str());
    throw std::runtime_error("truth file " + part + ": cannot write: " + std::strerror(errno));
  }
  if (std::rename(part.c_str(), path.c_str()) != 0) fail("cannot rename into place");
}

int WriteTruthMemfd(const config::Scenario& s, int count, const std::function<bool()>& cancelled) {
  RequireSimulated(s, "truth memfd");
  const int fd = memfd_create("coplan-truth", 0);  // inherited across exec: the children read it
  if (fd < 0) throw std::runtime_error(std::string("truth memfd: cannot create: ") + std::strerror(errno));
  const int wfd = dup(fd);
  FILE* f = wfd >= 0 ? fdopen(wfd, "wb") : nullptr;
  if (f == nullptr) {
    if (wfd >= 0) close(wfd);
    close(fd);
    throw std::runtime_error(std::string("truth memfd: cannot write: ") + std::strerror(errno));
  }
  bool ok = false;
  try {
    ok = WriteFrames(s, count, f, "memfd", cancelled);
  } catch (...) {
    std::fclose(f);
    close(fd);
    throw;
  }
  const int err = errno;
  if (std::fclose(f) != 0 || !ok) {
    close(fd);
    throw std::runtime_error(std::string("truth memfd: cannot write: ") + std::strerror(ok ? errno : err));
  }
  return fd;
}

PdeFrames MapTruthFile(const config::Scenario& s, const std::string& path) {
  RequireSimulated(s, "--truth-file " + path);
  auto fail = [&](const std::string& why) { throw InputError("--truth-file " + path + ": " + why); };
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  Header file{};
  const bool head_ok = fstat(fd, &st) == 0 && st.st_size >= static_cast<off_t>(kTruthHeaderBytes) &&
                       pread(fd, &file, sizeof file, 0) == static_cast<ssize_t>(sizeof file);
  if (!head_ok) {
    close(fd);
    fail("shorter than a truth file's header");
  }
  const PdeFieldOptions o = PdeOptions(s);
  const std::string why = Mismatch(file, MakeHeader(o, file.count, o.Substeps()));
  if (!why.empty()) {
    close(fd);
    fail(why);
  }
  const size_t bytes =
      kTruthHeaderBytes + static_cast<size_t>(file.count) * PdeFrames::FrameSize(o.nx, o.ny) * sizeof(double);
  if (static_cast<size_t>(st.st_size) != bytes) {
    close(fd);
    fail("is " + std::to_string(st.st_size) + " bytes, its header says " + std::to_string(bytes) +
         " (cut short or overwritten)");
  }
  void* base = mmap(nullptr, bytes, PROT_READ, MAP_SHARED, fd, 0);
  close(fd);  // the mapping keeps the file
  if (base == MAP_FAILED) fail(std::string("cannot map: ") + std::strerror(errno));
  PdeFrames frames;
  frames.count = file.count;
  const double* first = reinterpret_cast<const double*>(static_cast<const char*>(base) + kTruthHeaderBytes);
  frames.data = std::shared_ptr<const double>(first, [base, bytes](const double*) { munmap(base, bytes); });
  return frames;
}

void UseTruthFile(FieldSource* truth, const config::Scenario& s, const std::string& path) {
  if (path.empty()) return;
  RequireSimulated(s, "--truth-file " + path);
  auto* pde = dynamic_cast<PdeField*>(truth);
  if (pde == nullptr) throw InputError("--truth-file " + path + ": this process's truth is not the simulated field");
  pde->UseFrames(MapTruthFile(s, path));
}

std::unique_ptr<FieldSource> MakeFieldSource(const config::Scenario& s, const std::string& truth_file) {
  auto truth = MakeFieldSource(s);
  UseTruthFile(truth.get(), s, truth_file);
  return truth;
}

}  // namespace coplan
