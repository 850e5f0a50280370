/* motor.c - peak torque-speed envelope (constant torque to the base speed,
 * constant power above it, nothing at or beyond the maximum speed), and the
 * efficiency that turns mechanical into electrical power, eq. (5)-(6). */
#include <math.h>

#include "aev/model.h"

double aev_motor_base_speed_radps(const aev_motor_params *p) {
  return p->max_power_w / p->max_torque_nm;
}

double aev_motor_max_torque_nm(const aev_motor_params *p, double speed_radps) {
  double w = fabs(speed_radps);
  if (w >= p->max_speed_radps) return 0.0;
  if (w * p->max_torque_nm <= p->max_power_w) return p->max_torque_nm;
  return p->max_power_w / w;
}

/* Index i such that axis[i] <= x < axis[i+1], clamped to the table; *frac
 * is the position inside that cell in [0, 1]. */
static int map_cell(const double *axis, int n, double x, double *frac) {
  int lo = 0, hi = n - 1;
  if (x <= axis[0]) {
    *frac = 0.0;
    return 0;
  }
  if (x >= axis[n - 1]) {
    *frac = 1.0;
    return n - 2;
  }
  while (hi - lo > 1) {
    int mid = (lo + hi) / 2;
    if (axis[mid] <= x)
      lo = mid;
    else
      hi = mid;
  }
  *frac = (x - axis[lo]) / (axis[lo + 1] - axis[lo]);
  return lo;
}

void aev_motor_losses_generic(double max_torque_nm, double max_power_w,
                              double scale, double reference_power_w, int units,
                              aev_motor_losses *out) {
  double base = max_power_w / max_torque_nm;
  int n = units == 2 ? 2 : 1;
  /* one unit's machine: the reference, or a share of this envelope */
  double p_unit = reference_power_w > 0.0 ? reference_power_w : max_power_w / n;
  double t_unit = p_unit / base;
  out->enabled = 1;
  out->iron_exponent = 1.5;
  /* the coefficients of all n units together, splitting T as T / n each */
  out->copper_w_per_nm2 =
      AEV_LOSS_COPPER_SHARE * scale * p_unit / (t_unit * t_unit) / n;
  out->iron_w_per_radps_k =
      n * AEV_LOSS_IRON_SHARE * scale * p_unit / pow(base, out->iron_exponent);
  out->fixed_w = n * AEV_LOSS_FIXED_SHARE * scale * p_unit;
  out->generic_scale = scale;
  out->generic_reference_power_w =
      reference_power_w > 0.0 ? reference_power_w : 0.0;
  out->units = n;
}

static int map_cell(const double *axis, int n, double x, double *frac);

/* The map is over forward rotation: in reverse, motoring has T < 0, so the
 * torque is mirrored with the speed. */
static double loss_map_w(const aev_loss_map *m, double torque_nm,
                         double speed_radps) {
  double t = speed_radps < 0.0 ? -torque_nm : torque_nm, ft, fw;
  int it = map_cell(m->torque_nm, m->n_torque, t, &ft);
  int iw = map_cell(m->speed_radps, m->n_speed, fabs(speed_radps), &fw);
  double l00 = m->loss_w[it][iw], l01 = m->loss_w[it][iw + 1];
  double l10 = m->loss_w[it + 1][iw], l11 = m->loss_w[it + 1][iw + 1];
  return (1.0 - ft) * ((1.0 - fw) * l00 + fw * l01) +
         ft * ((1.0 - fw) * l10 + fw * l11);
}

double aev_motor_loss_w(const aev_motor_params *p, double torque_nm,
                        double speed_radps) {
  const aev_motor_losses *l = &p->losses;
  if (torque_nm == 0.0) return 0.0;
  if (p->loss_map.n_torque >= 2 && p->loss_map.n_speed >= 2)
    return loss_map_w(&p->loss_map, torque_nm, speed_radps);
  if (!l->enabled) return 0.0;
  double w = fabs(speed_radps);
  double iron =
      w > 0.0 ? l->iron_w_per_radps_k * pow(w, l->iron_exponent) : 0.0;
  double t2 = torque_nm * torque_nm;
  double all = l->fixed_w + l->copper_w_per_nm2 * t2 + iron;
  if (l->units != 2 || fabs(torque_nm) > 0.5 * p->max_torque_nm) return all;
  /* One of two equal units: half the fixed and iron losses, and for the
   * same torque twice the copper losses of the pair (a unit of half the
   * torque rating has twice the copper coefficient of the two together,
   * which split T as T/2 each: 2 k (T/2)^2 * 2 = k T^2). */
  double one = 0.5 * l->fixed_w + 2.0 * l->copper_w_per_nm2 * t2 + 0.5 * iron;
  return one < all ? one : all;
}

static double loss_model_efficiency(const aev_motor_params *p, double torque_nm,
                                    double speed_radps) {
  double pm = fabs(torque_nm * speed_radps);
  if (pm <= 0.0) return 1.0;
  double loss = aev_motor_loss_w(p, torque_nm, speed_radps);
  int generating = torque_nm * speed_radps < 0.0;
  if (!generating) return pm / (pm + loss);
  return loss < pm ? (pm - loss) / pm : 0.0;
}

double aev_motor_efficiency(const aev_motor_params *p, double torque_nm,
                            double speed_radps) {
  const aev_efficiency_map *m = &p->map;
  double ft, fw;
  if (p->losses.enabled || p->loss_map.n_torque >= 2)
    return loss_model_efficiency(p, torque_nm, speed_radps);
  if (m->n_speed < 2 || m->n_torque < 2) return p->efficiency;
  int it = map_cell(m->torque_nm, m->n_torque, fabs(torque_nm), &ft);
  int iw = map_cell(m->speed_radps, m->n_speed, fabs(speed_radps), &fw);
  double e00 = m->eff[it][iw], e01 = m->eff[it][iw + 1];
  double e10 = m->eff[it + 1][iw], e11 = m->eff[it + 1][iw + 1];
  return (1.0 - ft) * ((1.0 - fw) * e00 + fw * e01) +
         ft * ((1.0 - fw) * e10 + fw * e11);
}

double aev_motor_electrical_power_w(const aev_motor_params *p, double torque_nm,
                                    double speed_radps, double mech_power_w) {
  /* A loss is a loss in either quadrant, at stall too: a held torque costs
   * its copper losses, and generating below the losses draws from the bus. */
  if (p->losses.enabled || p->loss_map.n_torque >= 2)
    return mech_power_w + aev_motor_loss_w(p, torque_nm, speed_radps);
  double eta = aev_motor_efficiency(p, torque_nm, speed_radps);
  return mech_power_w >= 0.0 ? mech_power_w / eta : mech_power_w * eta;
}
