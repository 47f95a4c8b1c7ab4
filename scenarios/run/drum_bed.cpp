#include "scenarios/run/drum_bed.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "scenarios/schema/schema.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;

namespace {
std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

[[noreturn]] void fail(const fs::path& file, std::size_t line, const std::string& what) {
  std::ostringstream os;
  os << file.string();
  if (line > 0) os << ':' << line;
  os << ": " << what;
  throw ScenarioError(os.str());
}
}  // namespace

std::string drum_bed_csv_text(const particles::ParticleState& p, const DrumBedHeader& h) {
  std::ostringstream os;
  os.precision(10);  // 1e-12 m at these sizes: far below the contact overlaps
  os << "# vgdr drum bed at the end of `vgdr run` (bed_final.csv): particle centres and radii, SI units.\n"
        "# Frame: the drum run's DEM world frame - origin on the drum axis at mid-length, drum axis = +y (the drum\n"
        "# turns about it), z up (gravity -z); the bed as the tumbling left it. Velocities are not written.\n"
        "# Read by the hopper fill `fill = \"drum_bed\"` (docs/hopper.md).\n";
  os << "# material = " << h.material << '\n'
     << "# bond_number_used = " << h.bond_number_used << '\n'
     << "# drum_diameter_m = " << h.drum_diameter_m << '\n'
     << "# drum_length_m = " << h.drum_length_m << '\n'
     << "# periodic = " << (h.periodic ? "true" : "false") << '\n'
     << "# drum_axis = +y\n"
     << "# gravity = -z\n"
     << "# time_s = " << h.time_s << '\n'
     << "# speed_rpm = " << h.speed_rpm << '\n'
     << "# scenario = " << h.scenario << '\n'
     << "# seed = " << h.seed << '\n'
     << "# particles = " << p.size() << '\n'
     << "x_m,y_m,z_m,radius_m\n";
  for (std::size_t i = 0; i < p.size(); ++i) os << p.x[i] << ',' << p.y[i] << ',' << p.z[i] << ',' << p.radius[i] << '\n';
  return os.str();
}

std::string DrumBed::material() const {
  const auto it = meta.find("material");
  return it == meta.end() ? std::string() : it->second;
}

DrumBed read_drum_bed_csv(const fs::path& file) {
  std::ifstream in(file);
  if (!in) fail(file, 0, "cannot open the drum bed file");
  DrumBed bed;
  bed.file = file;
  std::string line;
  std::size_t n = 0;
  bool header = false;
  static const char* kHeader = "x_m,y_m,z_m,radius_m";
  while (std::getline(in, line)) {
    ++n;
    const std::string t = trim(line);
    if (t.empty()) continue;
    if (t[0] == '#') {
      const auto eq = t.find('=');
      if (eq != std::string::npos) bed.meta[trim(t.substr(1, eq - 1))] = trim(t.substr(eq + 1));
      continue;
    }
    if (!header) {
      std::string cols;
      for (char c : t)
        if (c != ' ' && c != '\t') cols += c;
      if (cols != kHeader) {
        std::string what = "expected the header line ";
        what.append(kHeader).append(", found \"").append(t).append("\"");
        fail(file, n, what);
      }
      header = true;
      continue;
    }
    double v[4];
    std::istringstream ls(t);
    std::string cell;
    int k = 0;
    bool extra = false;
    while (std::getline(ls, cell, ',')) {
      if (k >= 4) {
        extra = true;
        break;
      }
      const std::string c = trim(cell);
      std::size_t used = 0;
      try {
        v[k] = std::stod(c, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != c.size() || !std::isfinite(v[k])) {
        std::string what = "column ";
        what.append(std::to_string(k + 1)).append(": \"").append(c).append("\" is not a finite number");
        fail(file, n, what);
      }
      ++k;
    }
    if (k != 4 || extra) {
      std::string what = "expected 4 values x_m,y_m,z_m,radius_m, found \"";
      what.append(t).append("\"");
      fail(file, n, what);
    }
    if (!(v[3] > 0.0)) {
      std::string what = "radius_m = ";
      what.append(format_number(v[3])).append(" is outside the allowed range (0, inf)");
      fail(file, n, what);
    }
    bed.grains.push_back({v[0], v[1], v[2], v[3]});
  }
  if (!header) fail(file, n, std::string("no header line x_m,y_m,z_m,radius_m (is this a bed_final.csv?)"));
  if (bed.grains.empty()) fail(file, n, "no particles after the header");
  return bed;
}

}  // namespace vgdr::scenarios
