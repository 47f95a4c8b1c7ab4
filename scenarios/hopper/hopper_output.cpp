#include "scenarios/hopper/hopper_output.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <iostream>

#include "scenarios/report/heatmap.h"
#include "scenarios/report/plot.h"
#include "scenarios/report/results_dir.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
namespace ph = particles::hopper;
using nlohmann::json;

namespace {

json num_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json summary_json(const HopperScenario& s, const HopperRunResult& r) {
  const HopperSpec& h = s.hopper;
  json j;
  j["scenario"] = s.file.string();
  const ph::HopperGeometry g = hopper_geometry(h);
  j["geometry"] = {{"vessel", h.vessel},
                   {"wall_angle_from_horizontal_deg", g.flat_bottom() ? 0.0 : h.wall_angle_deg},
                   {"half_angle_from_vertical_deg", ph::half_angle_from_vertical_deg(g)},
                   {"particle_diameter_m", h.particle_diameter_m},
                   {"orifice_over_d", h.orifice_over_d},
                   {"orifice_diameter_m", h.orifice_over_d * h.particle_diameter_m},
                   {"top_diameter_m", h.top_diameter_over_d * h.particle_diameter_m},
                   {"cone_height_m", g.cone_height_m()},
                   {"bin_height_m", h.bin_height_over_d * h.particle_diameter_m},
                   {"vibration_amplitude_m", h.vibration_amplitude_m},
                   {"vibration_frequency_Hz", h.vibration_frequency_Hz}};
  j["material"] = {{"name", s.material.name}, {"bond_number", s.material.dem.bond_number},
                   {"mu_s_pw", s.material.dem.mu_s_pw}, {"mu_d_pw", s.material.dem.mu_d_pw},
                   {"density_kg_m3", s.material.dem.density_kg_m3}};
  const auto& st = r.stats;
  j["regime"] = ph::regime_code(st.regime);
  j["regime_name"] = ph::regime_name(st.regime);
  j["particles"] = r.initial_particles;
  j["initial_mass_kg"] = r.initial_mass_kg;
  j["bulk_density_kg_m3"] = r.bulk_density_kg_m3;
  j["interior_bulk_density_kg_m3"] = r.interior_bulk_density_kg_m3;
  j["fill_height_m"] = r.fill_height_m;
  j["fill"] = h.fill;
  if (fill_kind(h) == ph::FillKind::drum_bed) {
    const auto& f = r.drum_fill;
    j["drum_bed_fill"] = {{"file", s.drum_bed.file.string()},
                          {"drum_material", s.drum_bed.material()},
                          {"source_grains", f.source_grains},
                          {"cells", f.transfer.cells},
                          {"blocks", f.transfer.blocks},
                          {"block_edge_m", f.transfer.block_edge_m},
                          {"placements", f.transfer.placements},
                          {"dropped_at_walls", f.transfer.dropped_at_walls},
                          {"dropped_at_seams", f.transfer.dropped_at_seams},
                          {"dropped_above_target", f.transfer.dropped_above_target},
                          {"target_particles", f.transfer.target},
                          {"reached_target", r.initial_particles >= f.transfer.target},
                          {"settled_with_cohesion", true}};
  }
  j["discharged_fraction"] = st.discharged_fraction;
  j["discharged_sideways_particles"] = r.discharged_sideways;
  j["steady_rate_kg_s"] = st.steady_rate_kg_s;
  j["beverloo_rose_tanaka_rate_kg_s"] = r.beverloo_rate_kg_s;
  j["beverloo_flat_bottom_rate_kg_s"] = r.beverloo_flat_rate_kg_s;
  j["beverloo_density"] = "interior_bulk_density_kg_m3";
  j["rate_over_beverloo_rose_tanaka"] = r.beverloo_rate_kg_s > 0.0 ? json(st.steady_rate_kg_s / r.beverloo_rate_kg_s) : json(nullptr);
  j["jenike"] = {{"effective_friction_angle_deg", r.jenike.effective_friction_angle_deg},
                 {"wall_friction_angle_deg", r.jenike.wall_friction_angle_deg},
                 {"mass_flow_half_angle_deg", r.jenike.mass_flow_half_angle_deg},
                 {"half_angle_from_vertical_deg", r.jenike.half_angle_from_vertical_deg},
                 {"expected", r.jenike.mass_flow ? "MF" : "FF"}};
  j["stoppages"] = st.stoppages;
  j["restarts"] = st.restarts;
  j["arched_at_end"] = st.arched_at_end;
  j["first_discharge_time_s"] = st.first_discharge_time_s;
  j["wall_to_core_speed_ratio"] = num_or_null(st.wall_to_core_speed_ratio);
  j["stagnant_fraction"] = num_or_null(st.stagnant_fraction);
  j["section_stagnant_fraction"] = num_or_null(st.section_stagnant_fraction);
  j["settle_time_s"] = r.settle_time_s;
  j["discharge_end_time_s"] = r.samples.empty() ? 0.0 : r.samples.back().time_s;
  j["wall_time_s"] = r.wall_time_s;
  return j;
}

}  // namespace

void write_hopper_outputs(const HopperScenario& s, const HopperRunResult& r, const fs::path& folder, bool quiet) {
  write_staged_file(folder / "discharge.csv", [&](std::ostream& out) {
    out << "time_s,discharged_mass_kg,flow_rate_kg_s,wall_mean_speed_m_s,core_mean_speed_m_s,stagnant_fraction,"
           "section_stagnant_fraction\n";
    out.precision(9);
    for (std::size_t i = 0; i < r.samples.size(); ++i) {
      const auto& a = r.samples[i];
      double rate = 0.0;
      if (i > 0) rate = (a.discharged_mass_kg - r.samples[i - 1].discharged_mass_kg) / (a.time_s - r.samples[i - 1].time_s);
      out << a.time_s << ',' << a.discharged_mass_kg << ',' << rate << ',' << a.wall_mean_speed_m_s << ','
          << a.core_mean_speed_m_s << ',' << a.stagnant_fraction << ',' << a.section_stagnant_fraction << '\n';
    }
  });
  write_staged_file(folder / kRunSummaryFile, [&](std::ostream& out) { out << summary_json(s, r).dump(2) << '\n'; });
  PlotSpec p;
  p.title = "Hopper discharge: " + s.material.name + " (" + ph::regime_name(r.stats.regime) + ")";
  p.x_label = "time since gate opened [s]";
  p.y_label = "discharged mass [kg]";
  PlotSeries ser;
  ser.title = "discharged mass";
  for (const auto& a : r.samples) { ser.x.push_back(a.time_s); ser.y.push_back(a.discharged_mass_kg); }
  p.series.push_back(ser);
  std::string w = write_plot(folder, "discharge", p);
  if (!w.empty() && !quiet) std::cerr << "warning: " << w << "\n";
  HeatmapSpec hm;
  hm.title = "mean speed while flowing [m/s]";
  hm.x_label = "r [m]";
  hm.y_label = "z [m]";
  hm.value_label = "mean |v| [m/s]";
  hm.log_x = hm.log_y = false;
  hm.annotate = false;
  for (int iz = 0; iz < r.map_nz; ++iz)
    for (int ir = 0; ir < r.map_nr; ++ir) {
      const double val = r.map_mean_speed[static_cast<std::size_t>(iz * r.map_nr + ir)];
      if (!std::isfinite(val)) continue;
      hm.cells.push_back({ir * r.map_dr_m, (ir + 1) * r.map_dr_m, iz * r.map_dz_m, (iz + 1) * r.map_dz_m, val, ""});
    }
  if (!hm.cells.empty()) {
    w = write_heatmap(folder, "velocity_map", hm);
    if (!w.empty() && !quiet) std::cerr << "warning: " << w << "\n";
  }
}


}  // namespace vgdr::scenarios
