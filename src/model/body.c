/* body.c - road load of eq. (8)-(10): rolling resistance with the speed
 * polynomial of eq. (9) (speed in km/h / 100, as the paper writes it),
 * aerodynamic drag 0.5 rho Cd A v^2 (eq. (10)'s 1/21.15 with v in km/h is
 * rho = 1.2255 kg/m^3), and the grade force. */
#include <math.h>

#include "aev/model.h"

aev_road_load aev_body_road_load(const aev_body_params *p, double speed_mps,
                                 double grade) {
  aev_road_load r;
  double v = fabs(speed_mps);
  double x = v * 3.6 / 100.0; /* eq. (9) works in km/h / 100 */
  double x2 = x * x;
  double cos_t = 1.0, sin_t = 0.0;
  if (grade != 0.0) { /* the level road is the common case: skip the sqrt */
    cos_t = 1.0 / sqrt(1.0 + grade * grade);
    sin_t = grade * cos_t;
  }
  double weight_n = p->mass_kg * p->gravity_mps2;
  r.grade_n = weight_n * sin_t;
  if (p->coastdown) {
    /* The speed-independent and linear terms are the rolling part (they
     * scale with the normal force), the quadratic one the aerodynamic. A
     * negative b can make the first part negative at speed: it is moved to
     * the aerodynamic part, so that the sum stays A + B v + C v^2 and each
     * part stays >= 0 while the sum is. */
    double lin = (p->coast_a_n + p->coast_b_n_per_mps * v) * cos_t;
    double quad = p->coast_c_n_per_mps2 * v * v;
    if (lin < 0.0) quad += lin, lin = 0.0;
    r.rolling_n = lin;
    r.aero_n = quad > 0.0 ? quad : 0.0;
    return r;
  }
  double coeff = p->rolling_f0 + p->rolling_f1 * x + p->rolling_f4 * x2 * x2;
  r.rolling_n = weight_n * cos_t * coeff;
  r.aero_n = 0.5 * p->air_density_kg_m3 * p->drag_coefficient *
             p->frontal_area_m2 * v * v;
  return r;
}

double aev_body_inertial_mass_kg(const aev_body_params *p) {
  return p->mass_kg * p->rotating_mass_factor;
}
