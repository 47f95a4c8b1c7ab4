#include "scenarios/report/vtk.h"

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenarios/report/results_dir.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;

void write_vtk_snapshot(const fs::path& folder, int index, const particles::Bed& bed, double time_s) {
  char name[64];
  std::snprintf(name, sizeof name, "particles_%06d.vtk", index);
  {
    const auto& p = bed.engine().particles();
    write_staged_file(folder / name, [&](std::ostream& out) {
      out.precision(9);
      out << "# vtk DataFile Version 3.0\nvgdr particles t=" << time_s << " s\nASCII\nDATASET POLYDATA\n";
      out << "POINTS " << p.size() << " double\n";
      for (std::size_t i = 0; i < p.size(); ++i) out << p.x[i] << ' ' << p.y[i] << ' ' << p.z[i] << '\n';
      out << "VERTICES " << p.size() << ' ' << 2 * p.size() << '\n';
      for (std::size_t i = 0; i < p.size(); ++i) out << "1 " << i << '\n';
      out << "POINT_DATA " << p.size() << "\nSCALARS radius_m double 1\nLOOKUP_TABLE default\n";
      for (std::size_t i = 0; i < p.size(); ++i) out << p.radius[i] << '\n';
      out << "VECTORS velocity_m_s double\n";
      for (std::size_t i = 0; i < p.size(); ++i) out << p.vx[i] << ' ' << p.vy[i] << ' ' << p.vz[i] << '\n';
    });
  }
  std::snprintf(name, sizeof name, "walls_%06d.vtk", index);
  {
    const auto& w = bed.walls();
    write_staged_file(folder / name, [&](std::ostream& out) {
      out.precision(9);
      std::size_t nv = 0, nt = 0;
      for (std::uint32_t k = 0; k < w.wall_count(); ++k) {
        nv += w.body_mesh(k).vertices_m.size();
        nt += w.body_mesh(k).triangles.size();
      }
      out << "# vtk DataFile Version 3.0\nvgdr walls t=" << time_s << " s\nASCII\nDATASET POLYDATA\n";
      out << "POINTS " << nv << " double\n";
      for (std::uint32_t k = 0; k < w.wall_count(); ++k) {
        for (const auto& v : w.world_vertices(k)) out << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
      }
      out << "POLYGONS " << nt << ' ' << 4 * nt << '\n';
      std::size_t base = 0;
      for (std::uint32_t k = 0; k < w.wall_count(); ++k) {
        const auto& m = w.body_mesh(k);
        for (const auto& t : m.triangles) out << "3 " << base + t[0] << ' ' << base + t[1] << ' ' << base + t[2] << '\n';
        base += m.vertices_m.size();
      }
      out << "CELL_DATA " << nt << "\nSCALARS wall_id int 1\nLOOKUP_TABLE default\n";
      for (std::uint32_t k = 0; k < w.wall_count(); ++k) {
        for (std::size_t t = 0; t < w.body_mesh(k).triangles.size(); ++t) out << k << '\n';
      }
    });
  }
}

void remove_vtk_snapshots_from(const fs::path& folder, int first_index) {
  if (!fs::exists(folder)) return;
  std::vector<fs::path> stale;
  for (const auto& e : fs::directory_iterator(folder)) {
    const std::string name = e.path().filename().string();
    int index = -1;
    char tail = 0;
    // particles_<6 digits>.vtk or walls_<6 digits>.vtk, nothing else
    if ((std::sscanf(name.c_str(), "particles_%6d.vt%c", &index, &tail) == 2 ||
         std::sscanf(name.c_str(), "walls_%6d.vt%c", &index, &tail) == 2) &&
        tail == 'k' && name.size() == name.find('_') + 11 && index >= first_index) {
      stale.push_back(e.path());
    }
  }
  for (const auto& f : stale) fs::remove(f);
}

}  // namespace vgdr::scenarios
