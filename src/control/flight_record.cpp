#include "quadtrack/control/flight_record.hpp"

#include <cstdio>

namespace quadtrack::control {

const char* flight_csv_header() {
  return "t,mission_t,mode,result,segment,"
         "w_x,w_y,w_z,w_psi,"
         "x_des_x,x_des_y,x_des_z,x_des_psi,x_des_vx,x_des_vy,"
         "x,y,z,psi,vx,vy,"
         "u_f,u_s,u_z,u_psi,"
         "d,solve_us,residual,iterations,nmpc_status,estimate_status,pose_age_s,"
         "tpc_shift_x,tpc_shift_y,tpc_clamped,"
         "pose_t,pose_x,pose_y,pose_z,pose_psi,mismatch_ratio";
}

std::size_t format_flight_csv_row(const ControllerOutput& r, char* buffer, std::size_t size) {
  const auto& w = r.reference.w;
  const int n = std::snprintf(
      buffer, size,
      "%.4f,%.4f,%s,%s,%d,"
      "%.6f,%.6f,%.6f,%.6f,"
      "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,"
      "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,"
      "%.6f,%.6f,%.6f,%.6f,"
      "%.6f,%.2f,%.4g,%d,%s,%s,%.4f,"
      "%.6f,%.6f,%u",
      r.t, r.mission_t, to_string(r.mode), to_string(r.result), r.reference.segment, w(0), w(1),
      w(2), w(3), r.x_des(0), r.x_des(1), r.x_des(2), r.x_des(3), r.x_des(4), r.x_des(5), r.x(0),
      r.x(1), r.x(2), r.x(3), r.x(4), r.x(5), r.u(0), r.u(1), r.u(2), r.u(3), r.d_m, r.solve_us,
      r.residual, r.iterations, to_string(r.nmpc_status), estimation::to_string(r.estimate_status),
      r.pose_age_s, r.tpc.shift(0), r.tpc.shift(1), static_cast<unsigned>(r.tpc.clamped_mask));
  if (n < 0 || static_cast<std::size_t>(n) >= size) return 0;
  // The measured pose: empty fields (unknown) before the first accepted one.
  const auto& p = r.measured_pose;
  const int m = r.has_measured_pose
                    ? std::snprintf(buffer + n, size - static_cast<std::size_t>(n),
                                    ",%.4f,%.6f,%.6f,%.6f,%.6f", p.t_s, p.x, p.y, p.z, p.psi)
                    : std::snprintf(buffer + n, size - static_cast<std::size_t>(n), ",,,,,");
  if (m < 0 || static_cast<std::size_t>(n + m) >= size) return 0;
  // The measured / model gain (control/mismatch_monitor.hpp): empty while it cannot judge.
  const std::size_t at = static_cast<std::size_t>(n + m);
  const int k = r.mismatch.valid
                    ? std::snprintf(buffer + at, size - at, ",%.3f", r.mismatch.gain_ratio)
                    : std::snprintf(buffer + at, size - at, ",");
  if (k < 0 || at + static_cast<std::size_t>(k) >= size) return 0;
  return at + static_cast<std::size_t>(k);
}

}  // namespace quadtrack::control
