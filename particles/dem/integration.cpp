// Time integration: the velocity-Verlet step (half kick, drift with the domain and skin checks, forces,
// half kick) and the report of an invalid state.
#include "particles/dem.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "particles/dem/engine_internal.h"

namespace vgdr::particles {

using dem_detail::vec_str;

namespace {

struct DriftConstants {
  double dt, lox, loy, loz, hix, hiy, hiz, ylo, yhi, L, skin_half2;
};

// v += (F/m + g) hdt, w += T/I hdt over rows [b, e) (restrict parameters so that GCC vectorises it).
void half_kick_rows(std::size_t b, std::size_t e, double hdt, double gx, double gy, double gz,
                    double* __restrict vx, double* __restrict vy, double* __restrict vz, double* __restrict wx,
                    double* __restrict wy, double* __restrict wz, const double* __restrict fx,
                    const double* __restrict fy, const double* __restrict fz, const double* __restrict tx,
                    const double* __restrict ty, const double* __restrict tz, const double* __restrict inv_m,
                    const double* __restrict inv_I) {
  for (std::size_t i = b; i < e; ++i) {
    const double im = inv_m[i], iI = inv_I[i];
    vx[i] += (fx[i] * im + gx) * hdt;
    vy[i] += (fy[i] * im + gy) * hdt;
    vz[i] += (fz[i] * im + gz) * hdt;
    wx[i] += tx[i] * iI * hdt;
    wy[i] += ty[i] * iI * hdt;
    wz[i] += tz[i] * iI * hdt;
  }
}

void half_kick(ParticleState& p, std::size_t b, std::size_t e, double hdt, const Eigen::Vector3d& g) {
  half_kick_rows(b, e, hdt, g.x(), g.y(), g.z(), p.vx.data(), p.vy.data(), p.vz.data(), p.wx.data(), p.wy.data(),
                 p.wz.data(), p.fx.data(), p.fy.data(), p.fz.data(), p.tx.data(), p.ty.data(), p.tz.data(),
                 p.inv_mass.data(), p.inv_inertia.data());
}

// x += v dt over rows [b, e) (wrapped in y if periodic), the domain check and the list-displacement
// check. ok becomes 0 if a row left the domain or went non-finite; rebuild 1 if a row moved more than
// skin/2 since the last list build (reference positions xr, yr, zr).
template <bool Periodic>
void drift_rows(std::size_t b, std::size_t e, const DriftConstants& k, double* __restrict x, double* __restrict y,
                double* __restrict z, const double* __restrict vx, const double* __restrict vy,
                const double* __restrict vz, const double* __restrict wx, const double* __restrict wy,
                const double* __restrict wz, const double* __restrict xr, const double* __restrict yr,
                const double* __restrict zr, std::uint8_t* __restrict wrapped, int& ok_out, int& rebuild_out,
                double& max_v2_out) {
  const double dt = k.dt, L = k.L, half_L = 0.5 * k.L, ylo = k.ylo, yhi = k.yhi;
  const double big = std::numeric_limits<double>::max();
  int ok = 1, rebuild = 0;
  double max_v2 = 0.0;
  for (std::size_t i = b; i < e; ++i) {
    const double xx = x[i] + vx[i] * dt, zz = z[i] + vz[i] * dt;
    double yy = y[i] + vy[i] * dt;
    max_v2 = std::max(max_v2, vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]);
    if constexpr (Periodic) {
      const bool wrap = (yy >= yhi) | (yy < ylo);
      wrapped[i] = wrap ? 1 : 0;
      yy = yy >= yhi ? yy - L : (yy < ylo ? yy + L : yy);
    }
    x[i] = xx; y[i] = yy; z[i] = zz;
    // NaN fails every comparison; a non-finite spin makes the sum non-finite.
    const bool in_y = Periodic ? ((yy >= ylo) & (yy < yhi)) : ((yy >= k.loy) & (yy <= k.hiy));
    const bool inside = (xx >= k.lox) & (xx <= k.hix) & (zz >= k.loz) & (zz <= k.hiz) & in_y &
                        (std::abs(wx[i] + wy[i] + wz[i]) <= big);
    ok &= inside ? 1 : 0;
    double dy = yy - yr[i];
    if constexpr (Periodic) dy = dy > half_L ? dy - L : (dy < -half_L ? dy + L : dy);
    const double dx = xx - xr[i], dz = zz - zr[i];
    rebuild |= (dx * dx + dy * dy + dz * dz > k.skin_half2) ? 1 : 0;
  }
  ok_out &= ok;
  rebuild_out |= rebuild;
  max_v2_out = std::max(max_v2_out, max_v2);
}

}  // namespace

void DemEngine::step(WallContactSource& walls) {
  const std::size_t n = p_.size();
  if (!list_valid_) rebuild_neighbor_list();
  if (!forces_valid_) {
    slip_dt_ = 0.0;  // a pure evaluation at the current state: histories are not advanced
    compute_forces(walls);
  }
  const double dt = params_.timestep_s, hdt = 0.5 * dt;
  const Eigen::Vector3d g = params_.gravity_m_s2;
  const double ylo = params_.domain_lo_m.y(), yhi = params_.domain_hi_m.y(), L = yhi - ylo;
  const Eigen::Vector3d lo = params_.domain_lo_m, hi = params_.domain_hi_m;
  const bool periodic = params_.periodic_y;
  const double skin_half2 = 0.25 * params_.skin_m * params_.skin_m;
  const bool par = use_threads();
  std::vector<int> ok_t(static_cast<std::size_t>(chunks_), 1), rebuild_t(static_cast<std::size_t>(chunks_), 0);
  std::vector<double> max_v2_t(static_cast<std::size_t>(chunks_), 0.0);
  if (periodic) wrapped_.resize(n);
  auto kick_drift = [&](std::size_t b, std::size_t e, int t) {
    half_kick(p_, b, e, hdt, g);
    const DriftConstants k{dt, lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z(), ylo, yhi, L, skin_half2};
    int ok = 1, rebuild = 0;
    double max_v2 = 0.0;
    if (periodic) {
      drift_rows<true>(b, e, k, p_.x.data(), p_.y.data(), p_.z.data(), p_.vx.data(), p_.vy.data(), p_.vz.data(),
                       p_.wx.data(), p_.wy.data(), p_.wz.data(), x_ref_.data(), y_ref_.data(), z_ref_.data(),
                       wrapped_.data(), ok, rebuild, max_v2);
    } else {
      drift_rows<false>(b, e, k, p_.x.data(), p_.y.data(), p_.z.data(), p_.vx.data(), p_.vy.data(), p_.vz.data(),
                        p_.wx.data(), p_.wy.data(), p_.wz.data(), x_ref_.data(), y_ref_.data(), z_ref_.data(),
                        nullptr, ok, rebuild, max_v2);
    }
    ok_t[static_cast<std::size_t>(t)] &= ok;
    rebuild_t[static_cast<std::size_t>(t)] |= rebuild;
    max_v2_t[static_cast<std::size_t>(t)] = std::max(max_v2_t[static_cast<std::size_t>(t)], max_v2);
  };
  for_chunk_rows(par, kick_drift);
  int ok = 1, rebuild = 0;
  double max_v2 = 0.0;
  for (int t = 0; t < chunks_; ++t) {
    ok &= ok_t[static_cast<std::size_t>(t)];
    rebuild |= rebuild_t[static_cast<std::size_t>(t)];
    max_v2 = std::max(max_v2, max_v2_t[static_cast<std::size_t>(t)]);
  }
  // |x_new - x_old| = |v| dt to rounding (a few ulp of |x| <= 1e3 m and of |v| dt); wraps are flagged.
  // A non-finite speed leaves the bound non-finite, which the walls treat as no guarantee.
  wall_hint_displacement_m_ += std::sqrt(max_v2) * dt * (1.0 + 1e-12) + 1e-12;
  ++step_;
  time_s_ = double(step_) * dt;
  if (!ok) report_bad_state();
  if (rebuild) rebuild_neighbor_list();
  slip_dt_ = dt;
  compute_forces(walls, /*reduce=*/false);
  // The chunks' force sum fused with the half kick: each thread sums and kicks the rows it owns.
  auto kick = [&](std::size_t b, std::size_t e, int) {
    add_chunk_buffers(b, e);
    half_kick(p_, b, e, hdt, g);
  };
  for_chunk_rows(par, kick);
  for (std::size_t w = 0; w < wall_loads_.size(); ++w) {
    wall_load_sums_[w].force_N += wall_loads_[w].force_N;
    wall_load_sums_[w].moment_origin_N_m += wall_loads_[w].moment_origin_N_m;
  }
  ++accumulated_steps_;
}

void DemEngine::run(std::size_t steps, WallContactSource& walls) {
  for (std::size_t s = 0; s < steps; ++s) step(walls);
}

void DemEngine::report_bad_state() const {
  const Eigen::Vector3d lo = params_.domain_lo_m, hi = params_.domain_hi_m;
  const double dt = params_.timestep_s;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const Eigen::Vector3d x = p_.position(i), v = p_.velocity(i), w = p_.angular_velocity(i);
    std::ostringstream os;
    os.precision(9);
    if (!x.allFinite() || !v.allFinite() || !w.allFinite()) {
      os << "DEM run stopped at step " << step_ << ": particle " << p_.id[i] << " has a non-finite state (x = "
         << vec_str(x) << ", v = " << vec_str(v) << ", omega = " << vec_str(w)
         << "); likely cause: time step " << dt << " s too large for the contact stiffness, or overlapping "
         << "initial positions producing huge forces";
      throw DemRunError(os.str(), p_.id[i], step_);
    }
    bool inside = x.x() >= lo.x() && x.x() <= hi.x() && x.z() >= lo.z() && x.z() <= hi.z() &&
                  x.y() >= lo.y() && (params_.periodic_y ? x.y() < hi.y() : x.y() <= hi.y());
    if (!inside) {
      os << "DEM run stopped at step " << step_ << ": particle " << p_.id[i] << " escaped the domain box "
         << vec_str(lo) << " .. " << vec_str(hi) << " at x = " << vec_str(x) << " with v = " << vec_str(v)
         << " (|v| dt = " << v.norm() * dt << " m); likely cause: a gap or a wrong normal in a wall mesh, "
         << "a wall missing from the contact source, stiffness K1 too low for the load (deep overlaps), "
         << "a time step too large, or a domain box smaller than the vessel";
      throw DemRunError(os.str(), p_.id[i], step_);
    }
  }
  throw DemRunError("DEM run stopped at step " + std::to_string(step_) + ": invalid state", 0, step_);
}

}  // namespace vgdr::particles
