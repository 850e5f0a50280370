/* driver.c - the PI speed controller of the paper, eq. (1), with optional
 * feed-forward of the target acceleration and conditional-integration
 * anti-windup. */
#include "aev/model.h"

double aev_driver_step(const aev_driver_params *p, aev_driver_state *s,
                       double target_speed_mps, double actual_speed_mps,
                       double target_accel_mps2, double dt_s, int *clamped) {
  double error_mps = target_speed_mps - actual_speed_mps;
  double ff = p->ff_pedal_per_mps2 * target_accel_mps2;
  double integral_m = s->integral_m + error_mps * dt_s;
  double raw = ff + p->kp_per_mps * error_mps + p->ki_per_m * integral_m;
  int sat = raw > 1.0 || raw < -1.0;
  /* Conditional integration: keep the new integral unless the output is
   * saturated and the error drives it further into saturation; integrating
   * then would only wind it up. The output is the clamped raw value. */
  if (!((raw > 1.0 && error_mps > 0.0) || (raw < -1.0 && error_mps < 0.0)))
    s->integral_m = integral_m;
  if (clamped) *clamped = sat;
  if (raw > 1.0) return 1.0;
  if (raw < -1.0) return -1.0;
  return raw;
}
