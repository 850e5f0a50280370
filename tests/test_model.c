/* test_model.c - the model's physics against analytic expectations: the PI
 * driver (eq. 1), the motor envelope, efficiency map and loss model (eq.
 * 5-6), the gear (eq. 7), the road load (eq. 9-10 and the coast-down form),
 * the battery (eq. 2-4) with its limits, a closed-form coast-down, the
 * constant-torque launch, the exact driver, the regen/friction split,
 * SoC-window behaviour over UDDS, the powertrain's acceleration limits and
 * top speed, and the limit-flag names.
 *
 * Tolerances: where the expectation is the same arithmetic in another order,
 * the tolerance is "rounding" (1e-12 relative, about 4 orders above the
 * ~1e-16 of a double after a few dozen operations). Where the model is a
 * discretisation of an ODE, the tolerance comes from the explicit-Euler
 * error bound stated at the test. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h> /* after the four above, which it needs */

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "aev/cycle.h"
#include "aev/model.h"
#include "aev/sim.h"
#include "paper_vehicle.h"

#define KMH (1.0 / 3.6) /* m/s per km/h */
#define ROUNDING 1e-12  /* relative: same arithmetic, other order */

/* ---- helpers ---- */

#define ASSERT_NEAR(got, want, tol)                                            \
  do {                                                                         \
    double g_ = (got), w_ = (want), t_ = (tol);                                \
    if (!(fabs(g_ - w_) <= t_)) {                                              \
      print_error("%s = %.17g, want %.17g (abs tol %g, diff %g)\n", #got, g_,  \
                  w_, t_, g_ - w_);                                            \
      fail();                                                                  \
    }                                                                          \
  } while (0)

#define ASSERT_REL(got, want, rel)                                             \
  do {                                                                         \
    double g_ = (got), w_ = (want), r_ = (rel);                                \
    if (!(fabs(g_ - w_) <= r_ * fabs(w_))) {                                   \
      print_error("%s = %.17g, want %.17g (rel tol %g, rel diff %g)\n", #got,  \
                  g_, w_, r_, (g_ - w_) / w_);                                 \
      fail();                                                                  \
    }                                                                          \
  } while (0)

#define ASSERT_FLAGS_SET(flags, bits)                                          \
  do {                                                                         \
    uint32_t f_ = (flags), b_ = (bits);                                        \
    if ((f_ & b_) != b_) {                                                     \
      char s_[160];                                                            \
      print_error("flags %s = 0x%x (%s) lack 0x%x\n", #flags, f_,              \
                  aev_limit_format(f_, s_, sizeof s_), b_);                    \
      fail();                                                                  \
    }                                                                          \
  } while (0)

#define ASSERT_FLAGS_CLEAR(flags, bits)                                        \
  do {                                                                         \
    uint32_t f_ = (flags), b_ = (bits);                                        \
    if ((f_ & b_) != 0) {                                                      \
      char s_[160];                                                            \
      print_error("flags %s = 0x%x (%s) should not contain 0x%x\n", #flags,    \
                  f_, aev_limit_format(f_, s_, sizeof s_), b_);                \
      fail();                                                                  \
    }                                                                          \
  } while (0)

/* The paper's body quantities, derived here from the parameters. */
static double weight_n(const aev_vehicle *v) {
  return v->pt.body.mass_kg * v->pt.body.gravity_mps2;
}

static double rolling0_n(const aev_vehicle *v) {
  return weight_n(v) * v->pt.body.rolling_f0;
}

/* 0.5 rho Cd A: aero force per (m/s)^2 */
static double aero_k(const aev_vehicle *v) {
  const aev_body_params *b = &v->pt.body;
  return 0.5 * b->air_density_kg_m3 * b->drag_coefficient * b->frontal_area_m2;
}

/* Level road load with f1 = f4 = 0. */
static double road_n(const aev_vehicle *v, double speed_mps) {
  return rolling0_n(v) + aero_k(v) * speed_mps * speed_mps;
}

/* Peak traction force in the constant-torque region: T G eta / r. */
static double f_torque_n(const aev_vehicle *v) {
  const aev_powertrain_params *p = &v->pt;
  return p->motor.max_torque_nm * p->transmission.gear_ratio *
         p->transmission.efficiency / p->body.wheel_radius_m;
}

static void state_at(const aev_vehicle *v, double speed_mps,
                     aev_powertrain_state *s) {
  memset(s, 0, sizeof *s);
  s->speed_mps = speed_mps;
  s->battery.soc = v->pt.battery.soc_initial;
}

static aev_powertrain_input pedal_input(double pedal) {
  aev_powertrain_input in;
  memset(&in, 0, sizeof in);
  in.mode = AEV_DEMAND_PEDAL;
  in.pedal = pedal;
  return in;
}

static aev_powertrain_input accel_input(double accel_mps2) {
  aev_powertrain_input in;
  memset(&in, 0, sizeof in);
  in.mode = AEV_DEMAND_ACCEL;
  in.accel_mps2 = accel_mps2;
  return in;
}

static aev_cycle *udds(double dt_s) {
  aev_cycle *c = NULL;
  aev_error err = {0};
  if (aev_cycle_builtin("udds", dt_s, &c, &err) != AEV_OK) {
    print_error("udds: %s\n", err.message);
    fail();
  }
  assert_non_null(c);
  return c;
}

/* ==== 1. driver, eq. (1) ================================================= */

static void test_driver_proportional(void **state) {
  (void)state;
  aev_driver_params p = {3.0, 0.0, 0.0};
  aev_driver_state s = {0.0};
  int clamped = -1;
  /* error 0.1 m/s -> 3 * 0.1; the same two operations: rounding only */
  double u = aev_driver_step(&p, &s, 10.0, 9.9, 0.0, 0.1, &clamped);
  ASSERT_NEAR(u, 3.0 * (10.0 - 9.9), 1e-15);
  assert_int_equal(clamped, 0);
  u = aev_driver_step(&p, &s, 5.0, 5.25, 0.0, 0.1, &clamped);
  ASSERT_NEAR(u, -0.75, 1e-15); /* 0.25 is exact in binary */
  assert_int_equal(clamped, 0);
}

static void test_driver_integral(void **state) {
  (void)state;
  aev_driver_params p = {0.0, 0.3, 0.0};
  aev_driver_state s = {0.0};
  int clamped = -1;
  /* error 0.5 m/s for k steps of 0.1 s: integral 0.05 k m, output 0.3 * it.
   * Five additions of 0.05: rounding < 5 ulp(0.25) ~ 3e-16. */
  for (int k = 1; k <= 5; k++) {
    double u = aev_driver_step(&p, &s, 1.5, 1.0, 0.0, 0.1, &clamped);
    ASSERT_NEAR(s.integral_m, 0.05 * k, 1e-15);
    ASSERT_NEAR(u, 0.3 * 0.05 * k, 1e-15);
    assert_int_equal(clamped, 0);
  }
  /* a negative error integrates back down */
  aev_driver_step(&p, &s, 1.0, 1.5, 0.0, 0.1, &clamped);
  ASSERT_NEAR(s.integral_m, 0.2, 1e-15);
}

static void test_driver_clamp(void **state) {
  (void)state;
  aev_driver_params p = {3.0, 0.0, 0.0};
  aev_driver_state s = {0.0};
  int clamped = 0;
  /* raw 3 * 1 = 3 -> 1; raw -3 -> -1 */
  assert_true(aev_driver_step(&p, &s, 11.0, 10.0, 0.0, 0.1, &clamped) == 1.0);
  assert_int_equal(clamped, 1);
  clamped = 0;
  assert_true(aev_driver_step(&p, &s, 9.0, 10.0, 0.0, 0.1, &clamped) == -1.0);
  assert_int_equal(clamped, 1);
  /* NULL is allowed for clamped */
  assert_true(aev_driver_step(&p, &s, 20.0, 10.0, 0.0, 0.1, NULL) == 1.0);
}

static void test_driver_antiwindup(void **state) {
  (void)state;
  aev_driver_params p = {3.0, 0.3, 0.0};
  aev_driver_state s = {0.0};
  int clamped = 0;
  /* error +2: raw 6 + 0.3 * 0.2 > 1, the error pushes further: frozen */
  for (int k = 0; k < 50; k++) {
    double before = s.integral_m;
    assert_true(aev_driver_step(&p, &s, 12.0, 10.0, 0.0, 0.1, &clamped) == 1.0);
    assert_int_equal(clamped, 1);
    assert_true(s.integral_m == before);
  }
  assert_true(s.integral_m == 0.0);
  /* the same below: error -2 at -1 */
  for (int k = 0; k < 50; k++) {
    double before = s.integral_m;
    assert_true(aev_driver_step(&p, &s, 8.0, 10.0, 0.0, 0.1, &clamped) == -1.0);
    assert_true(s.integral_m == before);
  }
  /* Saturated high by a wound-up integral while the error is negative: the
   * integral must unwind (raw 3 * -0.1 + 0.3 * 9.99 = 2.697 > 1). */
  s.integral_m = 10.0;
  assert_true(aev_driver_step(&p, &s, 9.9, 10.0, 0.0, 0.1, &clamped) == 1.0);
  assert_int_equal(clamped, 1);
  ASSERT_NEAR(s.integral_m, 10.0 - 0.1 * 0.1, 1e-14);
}

/* The step in which the output first crosses the limit. model.h: "the
 * integral is frozen while the output is saturated and the error would push
 * it further". Here integrating would take the raw output past 1 with the
 * error still positive, so the controller is saturated: the pedal is 1 and
 * the integral stays. A persistent positive error must never leave a PI
 * controller parked below full pedal. */
static void test_driver_antiwindup_edge(void **state) {
  (void)state;
  /* pure I: integral 0.95 m, error 1 m/s, dt 0.1 s: raw 0.95 + 0.1 = 1.05 */
  aev_driver_params p = {0.0, 1.0, 0.0};
  aev_driver_state s = {0.95};
  int clamped = 0;
  for (int k = 0; k < 5; k++) {
    double u = aev_driver_step(&p, &s, 1.0, 0.0, 0.0, 0.1, &clamped);
    assert_int_equal(clamped, 1);
    assert_true(s.integral_m <= 0.95 + 0.1);
    ASSERT_NEAR(u, 1.0, 0.0);
  }
  /* the paper's gains: 3 * 0.33 + 0.3 * (0.03 + 0.033) = 1.0089 > 1 */
  aev_driver_params pp = {3.0, 0.3, 0.0};
  aev_driver_state ps = {0.03};
  double u = aev_driver_step(&pp, &ps, 10.33, 10.0, 0.0, 0.1, &clamped);
  assert_int_equal(clamped, 1);
  ASSERT_NEAR(u, 1.0, 0.0);
}

static void test_driver_feedforward(void **state) {
  (void)state;
  aev_driver_params p = {3.0, 0.0, 0.2};
  aev_driver_state s = {0.0};
  int clamped = -1;
  /* 0.2 * 2 + 3 * 0.05 = 0.55 (0.05 is the rounded 10.05 - 10) */
  double u = aev_driver_step(&p, &s, 10.05, 10.0, 2.0, 0.1, &clamped);
  ASSERT_NEAR(u, 0.2 * 2.0 + 3.0 * (10.05 - 10.0), 1e-15);
  assert_int_equal(clamped, 0);
  /* with no error only the feed-forward remains */
  u = aev_driver_step(&p, &s, 10.0, 10.0, -1.5, 0.1, &clamped);
  ASSERT_NEAR(u, 0.2 * -1.5, 1e-15);
}

/* ==== 2. motor envelope ================================================== */

static void test_motor_envelope(void **state) {
  (void)state;
  aev_vehicle v;
  paper_vehicle(&v);
  const aev_motor_params *m = &v.pt.motor;
  double base = 75000.0 / 230.0; /* 326.087 rad/s */
  ASSERT_REL(aev_motor_base_speed_radps(m), base, ROUNDING);
  ASSERT_NEAR(base / RPM_RADPS, 3113.9, 0.1); /* 3114 rpm */
  ASSERT_REL(aev_motor_max_torque_nm(m, 0.0), 230.0, ROUNDING);
  ASSERT_REL(aev_motor_max_torque_nm(m, 0.5 * base), 230.0, ROUNDING);
  /* at the corner both branches give 230 up to rounding of base * 230 */
  ASSERT_REL(aev_motor_max_torque_nm(m, base), 230.0, ROUNDING);
  ASSERT_REL(aev_motor_max_torque_nm(m, 1.5 * base), 75000.0 / (1.5 * base),
             ROUNDING);
  double w7999 = 7999.0 * RPM_RADPS;
  ASSERT_REL(aev_motor_max_torque_nm(m, w7999), 75000.0 / w7999, ROUNDING);
  assert_true(aev_motor_max_torque_nm(m, 8000.0 * RPM_RADPS) == 0.0);
  assert_true(aev_motor_max_torque_nm(m, 9000.0 * RPM_RADPS) == 0.0);
  /* the envelope depends on |speed| */
  ASSERT_REL(aev_motor_max_torque_nm(m, -1.5 * base), 75000.0 / (1.5 * base),
             ROUNDING);
  ASSERT_REL(aev_motor_max_torque_nm(m, -100.0), 230.0, ROUNDING);
  assert_true(aev_motor_max_torque_nm(m, -8000.0 * RPM_RADPS) == 0.0);
}

/* ==== 3. efficiency map ================================================== */

/* speed axis 50, 150, 250 rad/s; torque axis 20, 60, 100 N m */
static void map_motor(aev_motor_params *m) {
  static const double eff[3][3] = {
      {0.60, 0.70, 0.80}, {0.75, 0.90, 0.85}, {0.65, 0.88, 0.92}};
  memset(m, 0, sizeof *m);
  m->efficiency = 0.5; /* must not be used while the map is present */
  m->map.n_speed = 3;
  m->map.n_torque = 3;
  for (int i = 0; i < 3; i++) {
    m->map.speed_radps[i] = 50.0 + 100.0 * i;
    m->map.torque_nm[i] = 20.0 + 40.0 * i;
    for (int j = 0; j < 3; j++)
      m->map.eff[i][j] = eff[i][j];
  }
}

static void test_efficiency_map(void **state) {
  (void)state;
  aev_motor_params m;
  map_motor(&m);
  /* every node exactly (fractions 0 or 1) */
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      ASSERT_NEAR(
          aev_motor_efficiency(&m, m.map.torque_nm[i], m.map.speed_radps[j]),
          m.map.eff[i][j], 1e-15);
  /* cell centres: the mean of the four corners */
  ASSERT_NEAR(aev_motor_efficiency(&m, 40.0, 100.0),
              (0.60 + 0.70 + 0.75 + 0.90) / 4.0, 1e-15);
  ASSERT_NEAR(aev_motor_efficiency(&m, 80.0, 200.0),
              (0.90 + 0.85 + 0.88 + 0.92) / 4.0, 1e-15);
  ASSERT_NEAR(aev_motor_efficiency(&m, 40.0, 200.0),
              (0.70 + 0.80 + 0.90 + 0.85) / 4.0, 1e-15);
  /* an off-centre point: torque fraction 0.25 in [20, 60], speed fraction
   * 0.3 in [150, 250] */
  double ft = 0.25, fw = 0.3;
  ASSERT_NEAR(aev_motor_efficiency(&m, 30.0, 180.0),
              (1 - ft) * ((1 - fw) * 0.70 + fw * 0.80) +
                  ft * ((1 - fw) * 0.90 + fw * 0.85),
              1e-15);
  /* |torque| and |speed|: generating uses the same table */
  ASSERT_NEAR(aev_motor_efficiency(&m, -40.0, -100.0),
              aev_motor_efficiency(&m, 40.0, 100.0), 0.0);
  /* outside the table: clamped to the edge */
  ASSERT_NEAR(aev_motor_efficiency(&m, 0.0, 0.0), 0.60, 0.0);
  ASSERT_NEAR(aev_motor_efficiency(&m, 1000.0, 1000.0), 0.92, 0.0);
  ASSERT_NEAR(aev_motor_efficiency(&m, 0.0, 1000.0), 0.80, 0.0);
  ASSERT_NEAR(aev_motor_efficiency(&m, 1000.0, 0.0), 0.65, 0.0);
  ASSERT_NEAR(aev_motor_efficiency(&m, 40.0, 1000.0), (0.80 + 0.85) / 2.0,
              1e-15);
  ASSERT_NEAR(aev_motor_efficiency(&m, 5.0, 100.0), (0.60 + 0.70) / 2.0, 1e-15);
  /* electrical power at a node: motoring P / eta, generating P * eta */
  ASSERT_REL(aev_motor_electrical_power_w(&m, 60.0, 150.0, 9000.0),
             9000.0 / 0.90, ROUNDING);
  ASSERT_REL(aev_motor_electrical_power_w(&m, -60.0, 150.0, -9000.0),
             -9000.0 * 0.90, ROUNDING);
  /* no map: the constant, whatever the operating point */
  m.map.n_speed = 0;
  m.map.n_torque = 0;
  m.efficiency = 0.9;
  assert_true(aev_motor_efficiency(&m, 40.0, 100.0) == 0.9);
  assert_true(aev_motor_efficiency(&m, -500.0, 1e4) == 0.9);
  ASSERT_REL(aev_motor_electrical_power_w(&m, 100.0, 300.0, 30000.0),
             30000.0 / 0.9, ROUNDING);
  ASSERT_REL(aev_motor_electrical_power_w(&m, -100.0, 300.0, -30000.0),
             -27000.0, ROUNDING);
  assert_true(aev_motor_electrical_power_w(&m, 0.0, 0.0, 0.0) == 0.0);
}

/* ==== 3a. loss model ===================================================== */

/* The paper vehicle with the generic loss model of its own envelope (230
 * N m, 75 kW) at nominal scale in place of its constant efficiency. */
static void paper_loss_vehicle(aev_vehicle *v) {
  paper_vehicle(v);
  aev_motor_losses_generic(v->pt.motor.max_torque_nm, v->pt.motor.max_power_w,
                           1.0, 0.0, 1, &v->pt.motor.losses);
}

/* Explicit coefficients with round numbers: 100 W fixed, 0.1 W/(N m)^2
 * copper, 0.05 W/(rad/s)^1.5 iron. At 100 N m and 400 rad/s (40 kW):
 * copper 0.1 * 100^2 = 1000 W, iron 0.05 * 400^1.5 = 0.05 * 8000 = 400 W,
 * so the loss is 1500 W. */
static void loss_motor(aev_motor_params *m) {
  memset(m, 0, sizeof *m);
  m->max_torque_nm = 230.0;
  m->max_power_w = 75000.0;
  m->efficiency = 0.5; /* must not be used while the loss model is on */
  m->losses.enabled = 1;
  m->losses.fixed_w = 100.0;
  m->losses.copper_w_per_nm2 = 0.1;
  m->losses.iron_w_per_radps_k = 0.05;
  m->losses.iron_exponent = 1.5;
}

static void test_loss_model(void **state) {
  (void)state;
  aev_motor_params m;
  loss_motor(&m);
  ASSERT_REL(aev_motor_loss_w(&m, 100.0, 400.0), 1500.0, ROUNDING);
  /* the loss depends on T^2 and |w|: the same in all four quadrants */
  ASSERT_REL(aev_motor_loss_w(&m, -100.0, 400.0), 1500.0, ROUNDING);
  ASSERT_REL(aev_motor_loss_w(&m, 100.0, -400.0), 1500.0, ROUNDING);
  ASSERT_REL(aev_motor_loss_w(&m, -100.0, -400.0), 1500.0, ROUNDING);
  /* motoring (T and w of one sign, forwards or backwards): P / (P + loss) */
  ASSERT_REL(aev_motor_efficiency(&m, 100.0, 400.0), 40000.0 / 41500.0,
             ROUNDING);
  ASSERT_REL(aev_motor_efficiency(&m, -100.0, -400.0), 40000.0 / 41500.0,
             ROUNDING);
  /* generating (opposite signs): (P - loss) / P = 38500 / 40000 */
  ASSERT_REL(aev_motor_efficiency(&m, -100.0, 400.0), 0.9625, ROUNDING);
  ASSERT_REL(aev_motor_efficiency(&m, 100.0, -400.0), 0.9625, ROUNDING);
  /* electrical power: P + loss drawn, P - loss returned */
  ASSERT_REL(aev_motor_electrical_power_w(&m, 100.0, 400.0, 40000.0), 41500.0,
             ROUNDING);
  ASSERT_REL(aev_motor_electrical_power_w(&m, -100.0, 400.0, -40000.0),
             -38500.0, ROUNDING);
  /* generating with the loss above the power: 10 N m at 4 rad/s is 40 W,
   * the loss 100 + 0.1 * 100 + 0.05 * 8 = 110.4 W: nothing returns (the
   * efficiency is 0), and braking there draws 110.4 - 40 W from the bus */
  ASSERT_REL(aev_motor_loss_w(&m, -10.0, 4.0), 110.4, ROUNDING);
  assert_true(aev_motor_efficiency(&m, -10.0, 4.0) == 0.0);
  ASSERT_REL(aev_motor_electrical_power_w(&m, -10.0, 4.0, -40.0), 70.4,
             ROUNDING);
  /* the same point motoring draws 40 + 110.4 W */
  ASSERT_REL(aev_motor_electrical_power_w(&m, 10.0, 4.0, 40.0), 150.4,
             ROUNDING);
  /* T = 0: no loss at any speed, efficiency 1 */
  assert_true(aev_motor_loss_w(&m, 0.0, 400.0) == 0.0);
  assert_true(aev_motor_loss_w(&m, 0.0, 0.0) == 0.0);
  assert_true(aev_motor_efficiency(&m, 0.0, 400.0) == 1.0);
  assert_true(aev_motor_electrical_power_w(&m, 0.0, 400.0, 0.0) == 0.0);
  /* standstill with torque: fixed + copper, no iron; no mechanical power,
   * so the efficiency is 1 (either sign of torque) */
  ASSERT_REL(aev_motor_loss_w(&m, 100.0, 0.0), 1100.0, ROUNDING);
  assert_true(aev_motor_efficiency(&m, 100.0, 0.0) == 1.0);
  assert_true(aev_motor_efficiency(&m, -100.0, 0.0) == 1.0);
  /* but the held torque costs its loss: 1100 W from the bus, either sign */
  ASSERT_REL(aev_motor_electrical_power_w(&m, 100.0, 0.0, 0.0), 1100.0,
             ROUNDING);
  ASSERT_REL(aev_motor_electrical_power_w(&m, -100.0, 0.0, 0.0), 1100.0,
             ROUNDING);
  /* the iron exponent: k = 2 gives 0.05 * 400^2 = 8000 W of iron */
  m.losses.iron_exponent = 2.0;
  ASSERT_REL(aev_motor_loss_w(&m, 100.0, 400.0), 100.0 + 1000.0 + 8000.0,
             ROUNDING);
  ASSERT_REL(aev_motor_efficiency(&m, 100.0, 400.0), 40000.0 / 49100.0,
             ROUNDING);
  /* switched off: no loss, and the constant efficiency again */
  m.losses.enabled = 0;
  assert_true(aev_motor_loss_w(&m, 100.0, 400.0) == 0.0);
  assert_true(aev_motor_efficiency(&m, 100.0, 400.0) == 0.5);
}

/* The generic model of the paper's envelope (230 N m, 75 kW, base speed
 * 326.09 rad/s): at the corner point the loss is (0.08 + 0.005 + 0.0015) P,
 * so the efficiency is 1 / 1.0865 = 92.04 % motoring and 1 - 0.0865 =
 * 91.35 % generating. */
static void test_loss_model_generic(void **state) {
  (void)state;
  aev_motor_params m;
  loss_motor(&m);
  const double t_max = 230.0, p_max = 75000.0, base = p_max / t_max;
  aev_motor_losses_generic(t_max, p_max, 1.0, 0.0, 1, &m.losses);
  const aev_motor_losses *l = &m.losses;
  assert_int_equal(l->enabled, 1);
  assert_true(l->iron_exponent == 1.5);
  assert_true(l->generic_scale == 1.0);
  /* each share at its own reference point */
  ASSERT_REL(l->copper_w_per_nm2 * t_max * t_max, AEV_LOSS_COPPER_SHARE * p_max,
             ROUNDING);
  ASSERT_REL(l->iron_w_per_radps_k * pow(base, 1.5),
             AEV_LOSS_IRON_SHARE * p_max, ROUNDING);
  ASSERT_REL(l->fixed_w, AEV_LOSS_FIXED_SHARE * p_max, ROUNDING);
  ASSERT_REL(l->fixed_w, 112.5, ROUNDING);
  ASSERT_REL(l->copper_w_per_nm2, 6000.0 / 52900.0, ROUNDING);
  /* the corner point */
  double shares =
      AEV_LOSS_COPPER_SHARE + AEV_LOSS_IRON_SHARE + AEV_LOSS_FIXED_SHARE;
  ASSERT_REL(aev_motor_loss_w(&m, t_max, base), 6487.5, ROUNDING);
  ASSERT_REL(aev_motor_efficiency(&m, t_max, base), 1.0 / (1.0 + shares),
             ROUNDING);
  ASSERT_REL(aev_motor_efficiency(&m, t_max, base), 1.0 / 1.0865, ROUNDING);
  ASSERT_NEAR(aev_motor_efficiency(&m, t_max, base), 0.92, 0.001);
  ASSERT_REL(aev_motor_efficiency(&m, -t_max, base), 1.0 - shares, ROUNDING);
  /* a third of peak torque at 60 % of base speed (P = 0.2 P_max): the loss
   * is (0.08 / 9 + 0.005 * 0.6^1.5 + 0.0015) P_max, 94.0 % */
  double part = 0.08 / 9.0 + 0.005 * pow(0.6, 1.5) + 0.0015;
  ASSERT_REL(aev_motor_efficiency(&m, t_max / 3.0, 0.6 * base),
             0.2 / (0.2 + part), ROUNDING);
  ASSERT_NEAR(aev_motor_efficiency(&m, t_max / 3.0, 0.6 * base), 0.940, 0.001);
  /* 3 % of peak power at a tenth of peak torque and 30 % of base speed:
   * (0.0008 + 0.005 * 0.3^1.5 + 0.0015) P_max of loss, 90.6 % */
  ASSERT_NEAR(aev_motor_efficiency(&m, t_max / 10.0, 0.3 * base), 0.906, 0.001);
  /* losses scale linearly with scale, at every operating point */
  const double points[][2] = {
      {t_max, base}, {50.0, 100.0}, {-120.0, 700.0}, {10.0, 0.0}};
  const double scales[] = {0.5, 2.0, 3.7};
  for (size_t j = 0; j < sizeof scales / sizeof scales[0]; j++) {
    aev_motor_params ms = m;
    aev_motor_losses_generic(t_max, p_max, scales[j], 0.0, 1, &ms.losses);
    assert_true(ms.losses.generic_scale == scales[j]);
    assert_true(ms.losses.iron_exponent == 1.5);
    ASSERT_REL(ms.losses.fixed_w, scales[j] * l->fixed_w, ROUNDING);
    ASSERT_REL(ms.losses.copper_w_per_nm2, scales[j] * l->copper_w_per_nm2,
               ROUNDING);
    ASSERT_REL(ms.losses.iron_w_per_radps_k, scales[j] * l->iron_w_per_radps_k,
               ROUNDING);
    for (size_t i = 0; i < sizeof points / sizeof points[0]; i++)
      ASSERT_REL(aev_motor_loss_w(&ms, points[i][0], points[i][1]),
                 scales[j] * aev_motor_loss_w(&m, points[i][0], points[i][1]),
                 ROUNDING);
  }
  /* the shares are of the envelope: a motor of twice the power (same base
   * speed) loses twice as much at the same relative point */
  aev_motor_params big = m;
  aev_motor_losses_generic(2.0 * t_max, 2.0 * p_max, 1.0, 0.0, 1, &big.losses);
  ASSERT_REL(aev_motor_loss_w(&big, 2.0 * t_max, base),
             2.0 * aev_motor_loss_w(&m, t_max, base), ROUNDING);
}

/* Drive units and a reference machine (docs/model.md section 2.1). Two
 * units of a 75 kW / 230 N m envelope are each a 37.5 kW / 115 N m unit:
 * together fixed 2 x 0.0015 x 37.5 kW = 112.5 W, copper (split T / 2 each)
 * 0.08 x 37.5 kW / 115^2 / 2, iron 2 x 0.005 x 37.5 kW at base speed -- the
 * coefficients of the single-unit model of the whole envelope. With
 * reference_power_w each unit is the reference machine instead, whatever
 * the envelope's peak power. */
static void test_loss_model_generic_units_reference(void **state) {
  (void)state;
  const double t_max = 230.0, p_max = 75000.0, base = p_max / t_max;
  aev_motor_params one, two;
  loss_motor(&one);
  loss_motor(&two);
  aev_motor_losses_generic(t_max, p_max, 1.0, 0.0, 1, &one.losses);
  aev_motor_losses_generic(t_max, p_max, 1.0, 0.0, 2, &two.losses);
  assert_int_equal(one.losses.units, 1);
  assert_int_equal(two.losses.units, 2);
  assert_true(two.losses.generic_reference_power_w == 0.0);
  ASSERT_REL(two.losses.fixed_w, one.losses.fixed_w, ROUNDING);
  ASSERT_REL(two.losses.copper_w_per_nm2, one.losses.copper_w_per_nm2,
             ROUNDING);
  ASSERT_REL(two.losses.iron_w_per_radps_k, one.losses.iron_w_per_radps_k,
             ROUNDING);
  ASSERT_REL(two.losses.copper_w_per_nm2, 0.08 * 37500.0 / (115.0 * 115.0) / 2,
             ROUNDING);
  /* below one unit's peak torque (115 N m) one unit alone may be cheaper:
   * at 20 N m and base speed, one 37.5 kW unit loses 56.25 + 0.08 x 37500 x
   * (20/115)^2 + 187.5 = 334.5 W, both together 112.5 + 45.4 + 375 W */
  double t = 20.0;
  double alone = 0.0015 * 37500.0 + 0.08 * 37500.0 * (t / 115.0) * (t / 115.0) +
                 0.005 * 37500.0;
  ASSERT_REL(aev_motor_loss_w(&two, t, base), alone, ROUNDING);
  ASSERT_REL(alone, 334.5, 1e-3);
  /* above it both carry it: the single-unit figure */
  ASSERT_REL(aev_motor_loss_w(&two, 200.0, base),
             aev_motor_loss_w(&one, 200.0, base), ROUNDING);

  /* a reference machine of 150 kW at this base speed (460 N m): one unit
   * loses 225 W fixed, 0.08 x 150 kW x (T / 460)^2 copper, 750 W iron at
   * base speed, for a 75 kW or a 600 kW envelope alike */
  const double ref = 150000.0, t_ref = ref / base;
  const double envelopes[] = {0.5, 1.0, 8.0}; /* x 75 kW, x 230 N m */
  for (size_t j = 0; j < sizeof envelopes / sizeof envelopes[0]; j++) {
    double k = envelopes[j];
    aev_motor_params r1, r2;
    loss_motor(&r1);
    r1.max_torque_nm = k * t_max;
    r1.max_power_w = k * p_max;
    r2 = r1;
    aev_motor_losses_generic(k * t_max, k * p_max, 1.0, ref, 1, &r1.losses);
    aev_motor_losses_generic(k * t_max, k * p_max, 1.0, ref, 2, &r2.losses);
    assert_true(r1.losses.generic_reference_power_w == ref);
    ASSERT_REL(r1.losses.fixed_w, 225.0, ROUNDING);
    ASSERT_REL(r1.losses.copper_w_per_nm2, 0.08 * ref / (t_ref * t_ref),
               ROUNDING);
    ASSERT_REL(r1.losses.iron_w_per_radps_k * pow(base, 1.5), 750.0, ROUNDING);
    /* two reference units: twice the fixed and iron, half the copper */
    ASSERT_REL(r2.losses.fixed_w, 450.0, ROUNDING);
    ASSERT_REL(r2.losses.copper_w_per_nm2, 0.5 * r1.losses.copper_w_per_nm2,
               ROUNDING);
    ASSERT_REL(r2.losses.iron_w_per_radps_k, 2.0 * r1.losses.iron_w_per_radps_k,
               ROUNDING);
    /* below one unit's peak torque the cheaper of one reference machine
     * alone and both sharing */
    double tl = 0.2 * r1.max_torque_nm, wl = 0.5 * base;
    double both = r2.losses.fixed_w + r2.losses.copper_w_per_nm2 * tl * tl +
                  r2.losses.iron_w_per_radps_k * pow(wl, 1.5);
    double single = aev_motor_loss_w(&r1, tl, wl);
    ASSERT_REL(aev_motor_loss_w(&r2, tl, wl), single < both ? single : both,
               ROUNDING);
    /* the same loss at the same absolute point for every envelope */
    ASSERT_REL(aev_motor_loss_w(&r1, 100.0, 300.0),
               225.0 + 0.08 * ref * (100.0 / t_ref) * (100.0 / t_ref) +
                   750.0 * pow(300.0 / base, 1.5),
               ROUNDING);
  }
  /* a reference equal to the envelope's power is the plain generic model */
  aev_motor_params same;
  loss_motor(&same);
  aev_motor_losses_generic(t_max, p_max, 1.3, p_max, 1, &same.losses);
  aev_motor_params plain = same;
  aev_motor_losses_generic(t_max, p_max, 1.3, 0.0, 1, &plain.losses);
  ASSERT_REL(same.losses.fixed_w, plain.losses.fixed_w, ROUNDING);
  ASSERT_REL(same.losses.copper_w_per_nm2, plain.losses.copper_w_per_nm2,
             ROUNDING);
  ASSERT_REL(same.losses.iron_w_per_radps_k, plain.losses.iron_w_per_radps_k,
             ROUNDING);
}

/* ==== 4. transmission, eq. (7) ========================================== */

static void test_transmission(void **state) {
  (void)state;
  aev_transmission_params t = {4.5, 0.9};
  ASSERT_REL(aev_transmission_wheel_torque_nm(&t, 100.0), 405.0, ROUNDING);
  ASSERT_REL(aev_transmission_wheel_torque_nm(&t, -100.0), -500.0, ROUNDING);
  ASSERT_REL(aev_transmission_motor_torque_nm(&t, 405.0), 100.0, ROUNDING);
  ASSERT_REL(aev_transmission_motor_torque_nm(&t, -500.0), -100.0, ROUNDING);
  assert_true(aev_transmission_wheel_torque_nm(&t, 0.0) == 0.0);
  /* inverse of each other for both signs */
  for (double T = -230.0; T <= 230.0; T += 11.5) {
    double w = aev_transmission_wheel_torque_nm(&t, T);
    ASSERT_NEAR(aev_transmission_motor_torque_nm(&t, w), T, 1e-12 * 230.0);
    ASSERT_NEAR(aev_transmission_wheel_torque_nm(
                    &t, aev_transmission_motor_torque_nm(&t, T * 4.5)),
                T * 4.5, 1e-12 * 1035.0);
  }
}

/* ==== 5. body, eq. (9)-(10) ============================================== */

static void test_body_rolling(void **state) {
  (void)state;
  aev_vehicle v;
  paper_vehicle(&v);
  aev_body_params *b = &v.pt.body;
  double mg = b->mass_kg * b->gravity_mps2;
  /* f1 = f4 = 0: m g f0 at every speed */
  for (double s = 0.0; s <= 60.0; s += 7.5) {
    aev_road_load r = aev_body_road_load(b, s, 0.0);
    ASSERT_REL(r.rolling_n, mg * 0.021, ROUNDING);
    assert_true(r.grade_n == 0.0);
  }
  ASSERT_REL(mg * 0.021, 319.0, 1e-3); /* 1549 * 9.80665 * 0.021 = 319.01 */
  /* the polynomial in x = km/h / 100: x = 1 at 100 km/h, 0.5 at 50 km/h */
  b->rolling_f1 = 0.01;
  b->rolling_f4 = 0.002;
  ASSERT_REL(aev_body_road_load(b, 100.0 * KMH, 0.0).rolling_n,
             mg * (0.021 + 0.01 + 0.002), ROUNDING);
  ASSERT_REL(aev_body_road_load(b, 50.0 * KMH, 0.0).rolling_n,
             mg * (0.021 + 0.01 * 0.5 + 0.002 * 0.0625), ROUNDING);
  /* reversing: the load opposes motion, its magnitude depends on |v| */
  ASSERT_REL(aev_body_road_load(b, -100.0 * KMH, 0.0).rolling_n,
             mg * (0.021 + 0.01 + 0.002), ROUNDING);
}

static void test_body_aero(void **state) {
  (void)state;
  aev_vehicle v;
  paper_vehicle(&v);
  const aev_body_params *b = &v.pt.body;
  /* eq. (10): Cd A n^2 / 21.15 with n in km/h. With rho = 1.2255 the SI form
   * is Cd A n^2 / (2 * 3.6^2 / 1.2255) = Cd A n^2 / 21.15055: the paper's
   * constant is that rounded to 4 digits, 2.6e-5 relative -> 0.01 % holds. */
  aev_road_load r = aev_body_road_load(b, 100.0 * KMH, 0.0);
  ASSERT_REL(r.aero_n, 0.42 * 1.87 * 100.0 * 100.0 / 21.15, 1e-4);
  ASSERT_REL(r.aero_n, 0.5 * 1.2255 * 0.42 * 1.87 * pow(100.0 / 3.6, 2),
             ROUNDING);
  assert_true(aev_body_road_load(b, 0.0, 0.0).aero_n == 0.0);
  ASSERT_REL(aev_body_road_load(b, 50.0 * KMH, 0.0).aero_n, r.aero_n / 4.0,
             ROUNDING);
}

static void test_body_grade(void **state) {
  (void)state;
  aev_vehicle v;
  paper_vehicle(&v);
  const aev_body_params *b = &v.pt.body;
  double mg = b->mass_kg * b->gravity_mps2;
  /* grade 0.1: sin = 0.1 / sqrt(1.01), cos = 1 / sqrt(1.01) */
  aev_road_load r = aev_body_road_load(b, 20.0, 0.1);
  ASSERT_REL(r.grade_n, mg * 0.1 / sqrt(1.01), ROUNDING);
  ASSERT_REL(r.rolling_n, mg * 0.021 / sqrt(1.01), ROUNDING);
  ASSERT_REL(r.aero_n, aev_body_road_load(b, 20.0, 0.0).aero_n, ROUNDING);
  r = aev_body_road_load(b, 20.0, -0.1);
  ASSERT_REL(r.grade_n, -mg * 0.1 / sqrt(1.01), ROUNDING);
  ASSERT_REL(r.rolling_n, mg * 0.021 / sqrt(1.01), ROUNDING);
  /* inertial mass */
  ASSERT_REL(aev_body_inertial_mass_kg(b), 1549.0, ROUNDING);
}

/* ==== 5a. coast-down road load =========================================== */

/* The US coefficients, converted by hand with the exact constants: 1 lbf =
 * 4.4482216152605 N, 1 mph = 0.44704 m/s. */
#define LBF_N 4.4482216152605
#define MPH_MPS 0.44704

static void coastdown_body(aev_body_params *b, double a_lbf,
                           double b_lbf_per_mph, double c_lbf_per_mph2) {
  b->coastdown = 1;
  b->coast_a_n = a_lbf * LBF_N;
  b->coast_b_n_per_mps = b_lbf_per_mph * LBF_N / MPH_MPS;
  b->coast_c_n_per_mps2 = c_lbf_per_mph2 * LBF_N / (MPH_MPS * MPH_MPS);
}

static void test_body_coastdown(void **state) {
  (void)state;
  aev_vehicle v;
  paper_vehicle(&v); /* its f0, Cd and A must be ignored */
  aev_body_params *b = &v.pt.body;
  coastdown_body(b, 30.0, 0.2, 0.018);
  ASSERT_REL(b->coast_a_n, 133.446648457815, 1e-12);
  ASSERT_REL(b->coast_b_n_per_mps, 1.9900776732554, 1e-12);
  ASSERT_REL(b->coast_c_n_per_mps2, 0.40065092741810, 1e-12);
  /* 50 mph = 22.352 m/s: 30 + 0.2 * 50 + 0.018 * 2500 = 85 lbf, of which
   * 40 lbf rolling (A + B v) and 45 lbf aerodynamic (C v^2) */
  const double v50 = 50.0 * MPH_MPS;
  ASSERT_REL(v50, 22.352, ROUNDING);
  aev_road_load r = aev_body_road_load(b, 22.352, 0.0);
  ASSERT_REL(r.rolling_n + r.aero_n, 378.0988372971425, 1e-9);
  ASSERT_REL(r.rolling_n + r.aero_n, 85.0 * LBF_N, 1e-9);
  ASSERT_REL(r.rolling_n, 40.0 * LBF_N, 1e-9);
  ASSERT_REL(r.aero_n, 45.0 * LBF_N, 1e-9);
  assert_true(r.grade_n == 0.0);
  /* standstill: A alone; reversing: the magnitude of |v| */
  r = aev_body_road_load(b, 0.0, 0.0);
  ASSERT_REL(r.rolling_n, 30.0 * LBF_N, ROUNDING);
  assert_true(r.aero_n == 0.0);
  r = aev_body_road_load(b, -22.352, 0.0);
  ASSERT_REL(r.rolling_n + r.aero_n, 85.0 * LBF_N, 1e-9);
  /* grade 5 %: A + B v scales with cos = 1 / sqrt(1.0025), C v^2 does not;
   * the grade force is m g sin as without a coast-down */
  double mg = b->mass_kg * b->gravity_mps2, cos5 = 1.0 / sqrt(1.0025);
  r = aev_body_road_load(b, 22.352, 0.05);
  ASSERT_REL(r.rolling_n, 40.0 * LBF_N * cos5, 1e-9);
  ASSERT_REL(r.aero_n, 45.0 * LBF_N, 1e-9);
  ASSERT_REL(r.grade_n, mg * 0.05 * cos5, ROUNDING);
  r = aev_body_road_load(b, 22.352, -0.05);
  ASSERT_REL(r.rolling_n, 40.0 * LBF_N * cos5, 1e-9);
  ASSERT_REL(r.grade_n, -mg * 0.05 * cos5, ROUNDING);

  /* a one-step coast on the powertrain: the step's road load is the hand
   * value and the deceleration is 85 lbf / m */
  aev_powertrain_state s;
  aev_powertrain_output o;
  state_at(&v, 22.352, &s);
  aev_powertrain_input in = pedal_input(0.0);
  aev_powertrain_step(&v.pt, &s, &in, 0.01, &o);
  ASSERT_REL(o.road.rolling_n + o.road.aero_n, 85.0 * LBF_N, 1e-9);
  ASSERT_REL(o.accel_mps2, -85.0 * LBF_N / b->mass_kg, 1e-9);
}

/* A negative B (as some measured coast-downs have): once A + B v < 0 the
 * rolling part is 0 and the rest is taken off the aerodynamic part, so that
 * the total stays A + B v + C v^2. */
static void test_body_coastdown_negative_b(void **state) {
  (void)state;
  aev_vehicle v;
  paper_vehicle(&v);
  aev_body_params *b = &v.pt.body;
  coastdown_body(b, 30.0, -1.0, 0.018);
  /* 20 mph: A + B v = 10 lbf, C v^2 = 7.2 lbf, both as they are */
  aev_road_load r = aev_body_road_load(b, 20.0 * MPH_MPS, 0.0);
  ASSERT_REL(r.rolling_n, 10.0 * LBF_N, 1e-9);
  ASSERT_REL(r.aero_n, 7.2 * LBF_N, 1e-9);
  /* 50 mph: A + B v = -20 lbf, C v^2 = 45 lbf: 0 and 25 lbf */
  r = aev_body_road_load(b, 22.352, 0.0);
  assert_true(r.rolling_n == 0.0);
  ASSERT_REL(r.aero_n, 25.0 * LBF_N, 1e-9);
  ASSERT_REL(r.rolling_n + r.aero_n, (30.0 - 50.0 + 0.018 * 2500.0) * LBF_N,
             1e-9);
  /* on a grade the negative linear part scales with cos before it moves */
  double cos5 = 1.0 / sqrt(1.0025);
  r = aev_body_road_load(b, 22.352, 0.05);
  assert_true(r.rolling_n == 0.0);
  ASSERT_REL(r.aero_n, (45.0 - 20.0 * cos5) * LBF_N, 1e-9);
  /* both parts stay >= 0: with A = 5 lbf at 20 mph the sum would be
   * 5 - 20 + 7.2 = -7.8 lbf, and the road load is 0 instead (the road never
   * pushes the vehicle) */
  coastdown_body(b, 5.0, -1.0, 0.018);
  r = aev_body_road_load(b, 20.0 * MPH_MPS, 0.0);
  assert_true(r.rolling_n == 0.0);
  assert_true(r.aero_n == 0.0);
}

/* ==== 6. battery, eq. (2)-(4) ============================================ */

static void plain_battery(aev_battery_params *b) {
  memset(b, 0, sizeof *b);
  b->capacity_ah = 216.0;
  b->nominal_voltage_v = 360.0;
  b->coulombic_efficiency = 1.0;
  b->max_discharge_current_a = INFINITY;
  b->max_charge_current_a = INFINITY;
  b->soc_initial = 0.9;
  b->soc_min = 0.1;
  b->soc_max = 1.0;
}

static void test_battery_constant_power(void **state) {
  (void)state;
  aev_battery_params b;
  aev_battery_state s = {0.9};
  aev_battery_output o;
  plain_battery(&b);
  /* R = 0, 36 kW at 360 V: I = 2P / (OCV + sqrt(OCV^2)) = 72000 / 720 = 100
   * with every operand exact (sqrt(129600) = 360 is correctly rounded), so
   * the current is exactly 100 A. 3600 steps of 1 s: SoC drops by
   * 100 Ah / 216 Ah; rounding of 3600 subtractions < 3600 * ulp(0.9) / 2 =
   * 2e-13. */
  for (int k = 0; k < 3600; k++) {
    aev_battery_step(&b, &s, 36000.0, 1.0, &o);
    assert_true(o.current_a == 100.0);
    assert_true(o.voltage_v == 360.0);
    assert_true(o.power_w == 36000.0);
    assert_true(o.loss_w == 0.0);
    assert_int_equal(o.flags, 0);
  }
  ASSERT_NEAR(0.9 - s.soc, 100.0 / 216.0, 1e-12);
  /* the same hour in 36000 steps of 0.1 s */
  s.soc = 0.9;
  for (int k = 0; k < 36000; k++)
    aev_battery_step(&b, &s, 36000.0, 0.1, &o);
  ASSERT_NEAR(0.9 - s.soc, 100.0 / 216.0, 1e-11); /* 36000 * 5.6e-17 */
}

static void test_battery_resistance(void **state) {
  (void)state;
  aev_battery_params b;
  aev_battery_state s = {0.9};
  aev_battery_output o;
  plain_battery(&b);
  b.internal_resistance_ohm = 0.1;
  aev_battery_step(&b, &s, 36000.0, 1.0, &o);
  /* R I^2 - OCV I + P = 0, small root: (360 - sqrt(360^2 - 4 * 0.1 * 36000))
   * / 0.2 = 102.944 A */
  double i = (360.0 - sqrt(360.0 * 360.0 - 4.0 * 0.1 * 36000.0)) / 0.2;
  ASSERT_REL(o.current_a, i, 1e-9);
  ASSERT_REL(o.voltage_v, 360.0 - 0.1 * o.current_a, 1e-9);
  ASSERT_REL(o.voltage_v * o.current_a, 36000.0, 1e-9);
  ASSERT_REL(o.power_w, 36000.0, 1e-9);
  ASSERT_REL(o.ocv_v, 360.0, 0.0);
  ASSERT_REL(o.loss_w, 0.1 * o.current_a * o.current_a, 1e-9);
  ASSERT_REL(o.chemical_power_w, o.power_w + o.loss_w, 1e-9);
  assert_int_equal(o.flags, 0);
  ASSERT_REL(0.9 - s.soc, o.current_a / (3600.0 * 216.0), 1e-9);
  /* charging at 36 kW: I = -(sqrt(OCV^2 + 4 R P) - OCV) / 2R, V = OCV + R|I|
   */
  aev_battery_step(&b, &s, -36000.0, 1.0, &o);
  double ic = -(sqrt(360.0 * 360.0 + 4.0 * 0.1 * 36000.0) - 360.0) / 0.2;
  ASSERT_REL(o.current_a, ic, 1e-9);
  ASSERT_REL(o.voltage_v * o.current_a, -36000.0, 1e-9);
  assert_true(o.voltage_v > 360.0);
}

static void test_battery_power_limit(void **state) {
  (void)state;
  aev_battery_params b;
  aev_battery_state s = {0.9};
  aev_battery_output o;
  double max_d, max_c;
  uint32_t fd = 0, fc = 0;
  plain_battery(&b);
  b.internal_resistance_ohm = 0.1;
  /* unconstrained: the matched-load maximum OCV^2 / 4R = 324 kW at
   * I = OCV / 2R = 1800 A, V = 180 V */
  aev_battery_power_limits(&b, &s, 1.0, &max_d, &max_c, &fd, &fc);
  ASSERT_REL(max_d, 360.0 * 360.0 / 0.4, ROUNDING);
  assert_int_equal(fd, AEV_LIMIT_BATTERY_POWER);
  assert_true(max_c > 0.0);
  /* asking more saturates there */
  aev_battery_step(&b, &s, 500000.0, 1.0, &o);
  ASSERT_REL(o.current_a, 1800.0, ROUNDING);
  ASSERT_REL(o.voltage_v, 180.0, ROUNDING);
  ASSERT_REL(o.power_w, 324000.0, ROUNDING);
  ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_BATTERY_POWER);
  /* NULL flags are allowed */
  aev_battery_power_limits(&b, &s, 1.0, &max_d, &max_c, NULL, NULL);
}

static void test_battery_current_limit(void **state) {
  (void)state;
  aev_battery_params b;
  aev_battery_state s = {0.9};
  aev_battery_output o;
  double max_d, max_c;
  uint32_t fd = 0, fc = 0;
  plain_battery(&b);
  b.max_discharge_current_a = 200.0;
  b.max_charge_current_a = 50.0;
  aev_battery_power_limits(&b, &s, 1.0, &max_d, &max_c, &fd, &fc);
  ASSERT_REL(max_d, 200.0 * 360.0, ROUNDING);
  ASSERT_REL(max_c, 50.0 * 360.0, ROUNDING);
  assert_int_equal(fd, AEV_LIMIT_CURRENT);
  assert_int_equal(fc, AEV_LIMIT_CURRENT);
  /* 100 kW would need 277.8 A */
  aev_battery_step(&b, &s, 100000.0, 1.0, &o);
  assert_true(o.current_a == 200.0);
  ASSERT_REL(o.power_w, 72000.0, ROUNDING);
  ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_CURRENT);
  /* within the limit: not flagged */
  aev_battery_step(&b, &s, 36000.0, 1.0, &o);
  assert_true(o.current_a == 100.0);
  assert_int_equal(o.flags, 0);
  /* charging 36 kW would need -100 A */
  aev_battery_step(&b, &s, -36000.0, 1.0, &o);
  assert_true(o.current_a == -50.0);
  ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_CURRENT);
}

static void test_battery_soc_floor(void **state) {
  (void)state;
  aev_battery_params b;
  aev_battery_output o;
  plain_battery(&b);
  /* 1e-4 above the floor, 1 MW for 1 s: only 1e-4 * 3600 * 216 = 77.76 A
   * may flow; SoC ends on the floor. */
  aev_battery_state s = {b.soc_min + 1e-4};
  aev_battery_step(&b, &s, 1e6, 1.0, &o);
  ASSERT_REL(o.current_a, 1e-4 * 3600.0 * 216.0, 1e-9);
  ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_SOC);
  assert_true(s.soc == b.soc_min);
  /* on the floor: nothing at all */
  aev_battery_step(&b, &s, 1000.0, 1.0, &o);
  assert_true(o.current_a == 0.0);
  assert_true(o.power_w == 0.0);
  ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_SOC);
  assert_true(s.soc == b.soc_min);
  double max_d, max_c;
  uint32_t fd = 0;
  aev_battery_power_limits(&b, &s, 1.0, &max_d, &max_c, &fd, NULL);
  assert_true(max_d == 0.0);
  assert_int_equal(fd, AEV_LIMIT_SOC);
  assert_true(max_c > 0.0); /* charging is still possible */
  /* below the floor (e.g. a run started there): still nothing */
  s.soc = 0.05;
  aev_battery_step(&b, &s, 1000.0, 1.0, &o);
  assert_true(o.current_a == 0.0);
  assert_true(s.soc == 0.05);
}

static void test_battery_soc_ceiling(void **state) {
  (void)state;
  aev_battery_params b;
  aev_battery_output o;
  plain_battery(&b);
  b.soc_max = 0.95;
  b.coulombic_efficiency = 0.95;
  /* 1e-4 below the ceiling: |I| = 1e-4 * 3600 * 216 / 0.95, so that the
   * charge gained (0.95 |I| dt) is exactly the room left. */
  aev_battery_state s = {b.soc_max - 1e-4};
  aev_battery_step(&b, &s, -1e6, 1.0, &o);
  ASSERT_REL(o.current_a, -1e-4 * 3600.0 * 216.0 / 0.95, 1e-9);
  ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_SOC);
  assert_true(s.soc == b.soc_max);
  aev_battery_step(&b, &s, -1000.0, 1.0, &o);
  assert_true(o.current_a == 0.0);
  ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_SOC);
  assert_true(s.soc == b.soc_max);
}

static void test_battery_coulombic(void **state) {
  (void)state;
  aev_battery_params b;
  aev_battery_state s = {0.4};
  aev_battery_output o;
  plain_battery(&b);
  b.coulombic_efficiency = 0.95;
  /* charge 100 A (36 kW at 360 V, R = 0: exact) for 1 h: SoC rises
   * 0.95 * 100 / 216; rounding as in the discharge test */
  for (int k = 0; k < 3600; k++) {
    aev_battery_step(&b, &s, -36000.0, 1.0, &o);
    assert_true(o.current_a == -100.0);
  }
  ASSERT_NEAR(s.soc - 0.4, 0.95 * 100.0 / 216.0, 1e-12);
  /* the 5 % not stored is a loss: 0.05 * 360 * 100 = 1800 W */
  ASSERT_REL(o.loss_w, 1800.0, ROUNDING);
  ASSERT_REL(o.chemical_power_w, -0.95 * 36000.0, ROUNDING);
  /* discharge is not scaled */
  double before = s.soc;
  aev_battery_step(&b, &s, 36000.0, 3600.0, &o);
  ASSERT_NEAR(before - s.soc, 100.0 / 216.0, 1e-12);
}

static void test_battery_ocv_table(void **state) {
  (void)state;
  aev_battery_params b;
  plain_battery(&b);
  assert_true(aev_battery_ocv_v(&b, 0.5) == 360.0); /* empty table */
  b.n_ocv = 3;
  b.ocv_soc[0] = 0.1, b.ocv_v[0] = 320.0;
  b.ocv_soc[1] = 0.5, b.ocv_v[1] = 360.0;
  b.ocv_soc[2] = 0.9, b.ocv_v[2] = 380.0;
  /* linear inside, rounding of the fraction only */
  ASSERT_REL(aev_battery_ocv_v(&b, 0.1), 320.0, ROUNDING);
  ASSERT_REL(aev_battery_ocv_v(&b, 0.3), 340.0, ROUNDING);
  ASSERT_REL(aev_battery_ocv_v(&b, 0.5), 360.0, ROUNDING);
  ASSERT_REL(aev_battery_ocv_v(&b, 0.6), 365.0, ROUNDING);
  ASSERT_REL(aev_battery_ocv_v(&b, 0.7), 370.0, ROUNDING);
  ASSERT_REL(aev_battery_ocv_v(&b, 0.9), 380.0, ROUNDING);
  /* clamped */
  assert_true(aev_battery_ocv_v(&b, 0.0) == 320.0);
  assert_true(aev_battery_ocv_v(&b, 0.05) == 320.0);
  assert_true(aev_battery_ocv_v(&b, 0.95) == 380.0);
  assert_true(aev_battery_ocv_v(&b, 1.0) == 380.0);
  /* the step uses it: at SoC 0.7, R = 0, 37 kW -> I = 37000 / 370 = 100 A */
  aev_battery_state s = {0.7};
  aev_battery_output o;
  aev_battery_step(&b, &s, 37000.0, 1.0, &o);
  ASSERT_REL(o.ocv_v, 370.0, ROUNDING);
  ASSERT_REL(o.current_a, 100.0, ROUNDING);
}

/* ==== 7. analytic coast-down ============================================= */

static void test_coastdown(void **state) {
  (void)state;
  aev_vehicle v;
  aev_powertrain_state s;
  aev_powertrain_output o;
  paper_vehicle(&v);
  const double dt = 0.01, v0 = 100.0 * KMH;
  state_at(&v, v0, &s);
  aev_powertrain_input in = pedal_input(0.0);
  /* dv/dt = -(a + b v^2), a = g f0, b = 0.5 rho Cd A / m */
  double a = v.pt.body.gravity_mps2 * v.pt.body.rolling_f0;
  double b = aero_k(&v) / v.pt.body.mass_kg;
  double q = sqrt(a * b), phi0 = atan(v0 * sqrt(b / a));
  double t_stop = phi0 / q;
  double x_stop = log(1.0 / cos(phi0)) / b;
  /* Tolerance: the step is explicit Euler on a contracting ODE
   * (d/dv of the rhs = -2bv < 0, step factor in (0, 1)), so the global error
   * is at most t * dt / 2 * max|v''|, v'' = 2 b v (a + b v^2) <= 7.8e-3 at
   * v0: 2.3e-3 m/s at 60 s, where v = 9.2 m/s -> 2.5e-4 relative. 0.1 % holds
   * with margin 4. */
  double vpp_max = 2.0 * b * v0 * (a + b * v0 * v0);
  const int check_at[] = {1000, 3000, 6000};
  int next = 0;
  long k = 0;
  while (s.speed_mps > 0.0 && k < 200000) {
    aev_powertrain_step(&v.pt, &s, &in, dt, &o);
    k++;
    assert_true(o.wheel_force_n == 0.0);
    assert_true(o.friction_force_n == 0.0);
    assert_true(o.battery.power_w == 0.0);
    if (next < 3 && k == check_at[next]) {
      double t = k * dt;
      double want = sqrt(a / b) * tan(phi0 - q * t);
      ASSERT_REL(s.speed_mps, want, 1e-3);
      ASSERT_NEAR(s.speed_mps, want, t * dt / 2.0 * vpp_max);
      next++;
    }
  }
  assert_int_equal(next, 3);
  /* Stop time: the speed error at the end over the final deceleration a,
   * plus one step for the step in which it stops. */
  ASSERT_NEAR(k * dt, t_stop, t_stop * dt / 2.0 * vpp_max / a + dt);
  /* Distance: the integral of the speed error is below t_stop times the
   * bound above (0.4 m of 1242 m, 3e-4): 0.2 % holds. */
  ASSERT_REL(s.distance_m, x_stop, 2e-3);
  /* and it stays stopped */
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  assert_true(s.speed_mps == 0.0);
}

/* ==== 8. full throttle, constant torque ================================== */

static void test_full_throttle_constant_torque(void **state) {
  (void)state;
  aev_vehicle v;
  aev_powertrain_state s;
  aev_powertrain_output o;
  paper_vehicle(&v);
  const double dt = 0.01, m = v.pt.body.mass_kg;
  double ft = 230.0 * 4.5 * 0.9 / 0.284; /* 3279.9 N */
  ASSERT_REL(f_torque_n(&v), ft, ROUNDING);
  state_at(&v, 0.0, &s);
  aev_powertrain_input in = pedal_input(1.0);
  double wheel_base_mps = 75000.0 / 230.0 * 0.284 / 4.5; /* 20.6 m/s */
  for (int k = 0; k < 200; k++) {
    double v0 = s.speed_mps;
    aev_powertrain_step(&v.pt, &s, &in, dt, &o);
    /* road load at the start-of-step speed; the first step has no aero */
    double want = (ft - rolling0_n(&v) - aero_k(&v) * v0 * v0) / m;
    if (k == 0)
      ASSERT_REL(o.accel_mps2, (ft - 1549.0 * 9.80665 * 0.021) / m, 1e-9);
    ASSERT_REL(o.accel_mps2, want, 1e-9);
    ASSERT_REL(o.motor_torque_nm, 230.0, 1e-9);
    ASSERT_REL(o.wheel_force_n, ft, 1e-9);
    /* Full pedal asks for all the powertrain has; below the base speed the
     * peak torque is what binds, and that (only that) is reported. */
    assert_int_equal(o.flags, AEV_LIMIT_TORQUE);
  }
  assert_true(s.speed_mps < wheel_base_mps); /* still constant torque */
  ASSERT_REL(s.speed_mps, 3.8, 0.02);        /* ~1.91 m/s^2 for 2 s */
}

/* ==== 9. exact driver ==================================================== */

static void test_exact_driver(void **state) {
  (void)state;
  aev_vehicle v;
  aev_powertrain_state s;
  aev_powertrain_output o;
  paper_vehicle(&v);
  const double dt = 0.01, m = v.pt.body.mass_kg;
  /* within the envelope: delivered exactly (demand = m a + road, then
   * a = (demand - road) / m: rounding of ~4000 N, 1e-12 of 1 m/s^2 ) */
  const double reqs[] = {1.0, 0.3, -0.5, -1.0, 1.5};
  for (size_t i = 0; i < sizeof reqs / sizeof reqs[0]; i++) {
    state_at(&v, 50.0 * KMH, &s);
    aev_powertrain_input in = accel_input(reqs[i]);
    aev_powertrain_step(&v.pt, &s, &in, dt, &o);
    ASSERT_NEAR(o.accel_mps2, reqs[i], 1e-9);
    ASSERT_NEAR(s.speed_mps, 50.0 * KMH + reqs[i] * dt, 1e-9);
    assert_int_equal(o.flags, 0);
  }
  /* 6 m/s^2 at 20 km/h needs ~9600 N: torque-limited to F_T */
  state_at(&v, 20.0 * KMH, &s);
  aev_powertrain_input in = accel_input(6.0);
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  ASSERT_REL(o.accel_mps2, (f_torque_n(&v) - road_n(&v, 20.0 * KMH)) / m, 1e-9);
  ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_TORQUE | AEV_LIMIT_TRACKING);
  ASSERT_REL(o.motor_torque_nm, 230.0, 1e-9);
  /* -4 m/s^2 at 50 km/h, regen off: the 800 N friction brake */
  v.pt.brakes.regen_enabled = 0;
  state_at(&v, 50.0 * KMH, &s);
  in = accel_input(-4.0);
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  ASSERT_REL(o.accel_mps2, -(800.0 + road_n(&v, 50.0 * KMH)) / m, 1e-9);
  ASSERT_REL(o.friction_force_n, 800.0, ROUNDING);
  assert_true(o.wheel_force_n == 0.0);
  ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_FRICTION | AEV_LIMIT_TRACKING);
  ASSERT_FLAGS_CLEAR(o.flags, AEV_LIMIT_REGEN);
}

/* ==== 10. regen split ==================================================== */

/* Regen fading out from high_mps to low_mps. */
static void set_regen_fade(aev_vehicle *v, double low_mps, double high_mps) {
  v->pt.brakes.regen_fade_low_mps = low_mps;
  v->pt.brakes.regen_fade_high_mps = high_mps;
}

/* The paper's vehicle with regen fading out between 3 and 1 m/s. */
static void regen_fade_vehicle(aev_vehicle *v) {
  paper_vehicle(v);
  set_regen_fade(v, 1.0, 3.0);
}

static void test_regen_split(void **state) {
  (void)state;
  aev_vehicle v;
  aev_powertrain_state s;
  aev_powertrain_output o;
  regen_fade_vehicle(&v);
  const double dt = 0.01;
  /* -1 m/s^2 at 50 km/h: braking 1549 - 412 = 1137 N. Regen share
   * 0.5 / (0.9 * 0.9) = 0.617 -> 702 N regen, 435 N friction: within both
   * limits. Electrical return = regen * v_avg * eta_t * eta_m, braking
   * power = (regen + friction) * v_avg: the ratio is 0.5 by algebra,
   * rounding only. */
  state_at(&v, 50.0 * KMH, &s);
  aev_powertrain_input in = accel_input(-1.0);
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  assert_int_equal(o.flags, 0);
  ASSERT_NEAR(o.accel_mps2, -1.0, 1e-9);
  assert_true(o.friction_force_n > 0.0 && o.friction_force_n < 800.0);
  assert_true(o.regen_power_w > 0.0);
  double brake_power = -o.wheel_power_w + o.friction_power_w;
  ASSERT_REL(o.regen_power_w / brake_power, 0.5, 1e-6);
  ASSERT_REL(o.regen_power_w, -o.motor_elec_power_w, ROUNDING);
  double share_full =
      -o.wheel_force_n / (-o.wheel_force_n + o.friction_force_n);
  ASSERT_REL(share_full, 0.5 / (0.9 * 0.9), 1e-9);
  /* at 2 m/s the fade (1 -> 3 m/s) is at one half: half the share. -0.5 m/s^2
   * there is 775 - 319.5 = 455 N of braking, friction 455 * 0.69 < 800. */
  state_at(&v, 2.0, &s);
  in = accel_input(-0.5);
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  assert_int_equal(o.flags, 0);
  ASSERT_NEAR(o.accel_mps2, -0.5, 1e-9);
  double share_half =
      -o.wheel_force_n / (-o.wheel_force_n + o.friction_force_n);
  ASSERT_REL(share_half, 0.5 * share_full, 1e-9);
  ASSERT_REL(o.regen_power_w / (-o.wheel_power_w + o.friction_power_w), 0.25,
             1e-6);
  /* at fade_low: friction only (-0.5 m/s^2 is 455 N of braking there; a
   * gentler request would be met by the road load alone) */
  state_at(&v, 1.0, &s);
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  assert_true(o.wheel_force_n == 0.0);
  assert_true(o.regen_power_w == 0.0);
  assert_true(o.friction_force_n > 0.0);
}

/* regen_share: regen takes that share of the braking force, and the bus
 * gets regen * v_avg * eta_t * eta_m: with the paper's constant 0.9
 * motor, 0.7 x 0.81 = 0.567 of the braking power. With a loss model the
 * return follows its generating quadrant. */
static void test_regen_share(void **state) {
  (void)state;
  aev_vehicle v;
  aev_powertrain_state s;
  aev_powertrain_output o;
  regen_fade_vehicle(&v);
  v.pt.brakes.regen_efficiency = 0.2; /* unused while regen_share is set */
  v.pt.brakes.regen_share = 0.7;
  const double dt = 0.01;
  state_at(&v, 50.0 * KMH, &s);
  aev_powertrain_input in = accel_input(-1.0);
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  assert_int_equal(o.flags, 0);
  ASSERT_NEAR(o.accel_mps2, -1.0, 1e-9);
  double share = -o.wheel_force_n / (-o.wheel_force_n + o.friction_force_n);
  ASSERT_REL(share, 0.7, 1e-9);
  double brake_power = -o.wheel_power_w + o.friction_power_w;
  ASSERT_REL(o.regen_power_w / brake_power, 0.7 * 0.9 * 0.9, 1e-6);
  /* half the share at half the fade */
  state_at(&v, 2.0, &s);
  in = accel_input(-0.5);
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  ASSERT_REL(-o.wheel_force_n / (-o.wheel_force_n + o.friction_force_n), 0.35,
             1e-9);
  /* a loss model: the return is the regen power less the loss at the
   * generating point (T = regen force x eta_t / G r) */
  paper_loss_vehicle(&v);
  v.pt.brakes.regen_share = 1.0;
  state_at(&v, 50.0 * KMH, &s);
  in = accel_input(-1.0);
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  assert_true(o.friction_force_n == 0.0);
  const double gr = v.pt.transmission.gear_ratio / v.pt.body.wheel_radius_m;
  const double torque = -o.wheel_force_n * v.pt.transmission.efficiency / gr;
  const double v_avg = 50.0 * KMH - 0.5 * dt;
  const double p_mech = torque * v_avg * gr;
  const double loss = aev_motor_loss_w(&v.pt.motor, -torque, v_avg * gr);
  ASSERT_REL(o.regen_power_w, p_mech - loss, 1e-6);
  assert_true(loss > 0.0);
}

/* ==== 11. regen off over UDDS ============================================ */

typedef struct {
  double prev_soc;
  int increases;
  int steps;
  double min_soc;
  uint32_t flags_seen;
} soc_watch;

static int watch_soc(void *user, const aev_step_record *rec) {
  soc_watch *w = user;
  double soc = rec->state->battery.soc;
  if (w->steps > 0 && soc > w->prev_soc) w->increases++;
  if (w->steps == 0 || soc < w->min_soc) w->min_soc = soc;
  w->prev_soc = soc;
  w->steps++;
  w->flags_seen |= rec->out->flags;
  return 0;
}

static soc_watch run_udds(const aev_vehicle *v, aev_run_summary *r) {
  aev_cycle *c = udds(0.1);
  aev_run_options o;
  aev_error err = {0};
  soc_watch w = {0};
  aev_run_options_init(&o);
  o.on_step = watch_soc;
  o.user = &w;
  aev_status st = aev_run_cycle(v, c, &o, r, &err);
  if (st != AEV_OK) print_error("run: %s\n", err.message);
  assert_int_equal(st, AEV_OK);
  assert_int_equal(w.steps, (int)aev_cycle_length(c) - 1);
  aev_cycle_free(&c);
  assert_null(c);
  return w;
}

static void test_udds_regen_off_soc_monotone(void **state) {
  (void)state;
  aev_vehicle v;
  aev_run_summary r;
  paper_vehicle(&v);
  v.pt.brakes.regen_enabled = 0;
  soc_watch w = run_udds(&v, &r);
  assert_int_equal(w.increases, 0);
  assert_true(r.soc_end < r.soc_start);
  assert_true(r.energy.wheel_regen_j == 0.0);
  assert_true(r.energy.terminal_in_j == 0.0);
  /* with regen the SoC rises in braking steps */
  v.pt.brakes.regen_enabled = 1;
  w = run_udds(&v, &r);
  assert_true(w.increases > 0);
  assert_true(r.energy.terminal_in_j > 0.0);
}

/* ==== 12. SoC floor over UDDS; traction cut ============================== */

static void test_udds_tiny_battery(void **state) {
  (void)state;
  aev_vehicle v;
  aev_run_summary r;
  paper_vehicle(&v);
  /* 0.5 Ah * 0.8 window * 360 V = 144 Wh: far less than one UDDS */
  v.pt.battery.capacity_ah = 0.5;
  soc_watch w = run_udds(&v, &r);
  assert_true(w.min_soc >= v.pt.battery.soc_min); /* exact: never below */
  assert_true(r.soc_min >= v.pt.battery.soc_min);
  ASSERT_FLAGS_SET(w.flags_seen, AEV_LIMIT_SOC);
  assert_true(r.limit_time_s[6] > 0.0); /* bit 6 = AEV_LIMIT_SOC */
  ASSERT_NEAR(w.min_soc, v.pt.battery.soc_min, 1e-12); /* it got there */
}

static void test_traction_cut(void **state) {
  (void)state;
  aev_vehicle v;
  aev_powertrain_state s;
  aev_powertrain_output o;
  paper_vehicle(&v);
  v.pt.battery.capacity_ah = 0.5;
  const double dt = 0.01, m = v.pt.body.mass_kg;
  /* full battery, pedal 1 with traction cut: no drive force, no power */
  state_at(&v, 10.0, &s);
  aev_powertrain_input in = pedal_input(1.0);
  in.traction_cut = 1;
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  assert_true(o.wheel_force_n == 0.0);
  assert_true(o.battery.power_w == 0.0);
  ASSERT_REL(o.accel_mps2, -road_n(&v, 10.0) / m, ROUNDING);
  ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_SOC);
  /* braking still works: pedal -0.5 asks 0.5 * 3 * m = 2323.5 N; regen
   * takes 2323.5 - 800 N (friction saturated), all of it delivered */
  in = pedal_input(-0.5);
  in.traction_cut = 1;
  state_at(&v, 10.0, &s);
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  ASSERT_REL(o.accel_mps2, -(0.5 * 3.0 * m + road_n(&v, 10.0)) / m, 1e-9);
  assert_true(o.wheel_force_n < 0.0);
  assert_true(o.battery.power_w < 0.0);
  ASSERT_REL(o.friction_force_n, 800.0, 1e-9);
  /* the same on the SoC floor without a traction cut: the battery itself
   * gives no power, so no drive force, flagged SOC; braking still charges */
  s.battery.soc = v.pt.battery.soc_min;
  s.speed_mps = 10.0;
  in = pedal_input(1.0);
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  assert_true(o.wheel_force_n == 0.0);
  assert_true(s.battery.soc == v.pt.battery.soc_min);
  ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_SOC);
  in = pedal_input(-0.5);
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  assert_true(o.wheel_force_n < 0.0);
  assert_true(s.battery.soc > v.pt.battery.soc_min);
}

/* ==== 13. acceleration limits ============================================ */

static void test_accel_limits(void **state) {
  (void)state;
  aev_vehicle v;
  aev_powertrain_state s;
  paper_vehicle(&v);
  const double dt = 0.01, m = v.pt.body.mass_kg;
  double amax, dmax;
  /* standstill: the torque envelope less the rolling load (no aero) */
  state_at(&v, 0.0, &s);
  aev_powertrain_accel_limits(&v.pt, &s, 0.0, dt, 0, &amax, &dmax);
  ASSERT_REL(amax, (f_torque_n(&v) - rolling0_n(&v)) / m, 1e-6);
  ASSERT_REL(amax, (f_torque_n(&v) - rolling0_n(&v)) / m, ROUNDING);
  /* 150 km/h (motor 660 rad/s > base 326): power-limited. The step holds
   * F v_avg = 75 kW * 0.9 with v_avg = v0 + dt/(2m) (F - road): the
   * positive root of slope F^2 + (v0 - slope road) F - P = 0. Cancellation
   * in the textbook root loses ~v0 / (sqrt(disc) - bq) ~ 4e3 ulp: 1e-9. */
  double v150 = 150.0 * KMH, road = road_n(&v, v150);
  state_at(&v, v150, &s);
  aev_powertrain_accel_limits(&v.pt, &s, 0.0, dt, 0, &amax, &dmax);
  double slope = dt / (2.0 * m), bq = v150 - slope * road, pw = 75000.0 * 0.9;
  double f = (-bq + sqrt(bq * bq + 4.0 * slope * pw)) / (2.0 * slope);
  ASSERT_REL(amax, (f - road) / m, 1e-9);
  assert_true(amax < (f_torque_n(&v) - road) / m);
  ASSERT_REL(amax, (pw / v150 - road) / m, 1e-3); /* ~ P / v */
  /* maximum deceleration, regen off: friction plus road load, the least
   * over the stop: at its end (1 m/s), where the drag has gone */
  v.pt.brakes.regen_enabled = 0;
  state_at(&v, 50.0 * KMH, &s);
  aev_powertrain_accel_limits(&v.pt, &s, 0.0, dt, 0, &amax, &dmax);
  ASSERT_REL(dmax, (800.0 + road_n(&v, 1.0)) / m, ROUNDING);
  assert_true(dmax < (800.0 + road_n(&v, 50.0 * KMH)) / m);
  /* traction cut: no drive force, so the best it can do is coast: the
   * road load alone decelerates it (the limit is signed). */
  aev_powertrain_accel_limits(&v.pt, &s, 0.0, dt, 1, &amax, &dmax);
  ASSERT_REL(amax, -road_n(&v, 50.0 * KMH) / m, ROUNDING);
  /* a climb full power cannot hold: a negative limit. 10 km/h up 30 %
   * needs 0.287 g of force against 3280 N / (m g) = 0.216 g available. */
  state_at(&v, 10.0 * KMH, &s);
  aev_powertrain_accel_limits(&v.pt, &s, 0.30, dt, 0, &amax, &dmax);
  assert_true(amax < 0.0);
}

/* SUMO plans a stop at one deceleration down to standstill: the limit it is
 * given must not tighten while the car slows, or SUMO has to brake harder
 * than the car can. With regen, from 40 m/s (power-limited regen above the
 * motor's base speed) down to 1 m/s in 0.25 m/s steps. */
static void test_decel_limit_holds_over_a_stop(void **state) {
  (void)state;
  aev_vehicle v;
  aev_powertrain_state s;
  paper_vehicle(&v);
  const double dt = 1.0;
  double amax, prev = 0.0, at_1 = 0.0;
  state_at(&v, 1.0, &s);
  aev_powertrain_accel_limits(&v.pt, &s, 0.0, dt, 0, &amax, &at_1);
  for (double v0 = 40.0; v0 >= 1.0 - 1e-9; v0 -= 0.25) {
    double d;
    state_at(&v, v0, &s);
    aev_powertrain_accel_limits(&v.pt, &s, 0.0, dt, 0, &amax, &d);
    if (v0 < 40.0) assert_true(d >= prev - 1e-12);
    assert_true(d <= at_1 + 1e-12);
    prev = d;
  }
  /* below the base speed (326 rad/s, 20.6 m/s) regen is torque-limited and
   * the least is at 1 m/s; above it, power-limited regen is lower at speed */
  state_at(&v, 14.0, &s);
  double d14, d30;
  aev_powertrain_accel_limits(&v.pt, &s, 0.0, dt, 0, &amax, &d14);
  ASSERT_REL(d14, at_1, ROUNDING);
  state_at(&v, 30.0, &s);
  aev_powertrain_accel_limits(&v.pt, &s, 0.0, dt, 0, &amax, &d30);
  assert_true(d30 < at_1 - 0.01);
}

/* ==== 14. top speed ====================================================== */

/* A long downhill cannot spin the motor past its maximum speed: the brakes
 * (regen, then friction) hold the vehicle just below the speed it allows,
 * whether the demand is an acceleration (the exact driver, SUMO) or the
 * pedal, and the limit is reported. With a 9:1 gear the paper car's 8000
 * rpm are 26.44 m/s; a -10 % grade pulls with ~1500 N against ~650 N of
 * road load there, which regen (up to 230 N m) can hold. */
/* A full battery accepts no regen: the step says why (soc beside regen,
 * docs/model.md section 5), and the friction brake meeting the demand is
 * not a tracking miss. */
static void test_regen_full_battery_flags(void **state) {
  (void)state;
  aev_vehicle v;
  paper_vehicle(&v);
  aev_powertrain_state s = {0};
  s.speed_mps = 15.0;
  s.battery.soc = v.pt.battery.soc_max;
  aev_powertrain_input in = {0};
  in.mode = AEV_DEMAND_ACCEL;
  in.accel_mps2 = -0.3; /* within the 800 N friction brake */
  aev_powertrain_output o;
  aev_powertrain_step(&v.pt, &s, &in, 0.1, &o);
  assert_true(o.flags & AEV_LIMIT_REGEN);
  assert_true(o.flags & AEV_LIMIT_SOC);
  assert_false(o.flags & AEV_LIMIT_TRACKING);
  ASSERT_NEAR(o.regen_power_w, 0.0, 1e-9);
  ASSERT_REL(o.accel_mps2, -0.3, 1e-9);
  /* half full: regen takes its share, no limit */
  s.speed_mps = 15.0;
  s.battery.soc = 0.5;
  aev_powertrain_step(&v.pt, &s, &in, 0.1, &o);
  assert_false(o.flags & (AEV_LIMIT_REGEN | AEV_LIMIT_SOC));
}

static void test_motor_overspeed_downhill(void **state) {
  (void)state;
  aev_vehicle v;
  paper_vehicle(&v);
  v.pt.transmission.gear_ratio = 9.0;
  double w_max = v.pt.motor.max_speed_radps;
  double v_max = w_max * v.pt.body.wheel_radius_m / 9.0;
  ASSERT_NEAR(v_max, 26.44, 0.01);
  for (int mode = 0; mode < 2; mode++) {
    aev_powertrain_state s = {0};
    s.speed_mps = 20.0;
    s.battery.soc = 0.5;
    aev_powertrain_input in = {0};
    in.grade = -0.10;
    if (mode == 0) {
      in.mode = AEV_DEMAND_ACCEL;
      in.accel_mps2 = 0.5;
    } else {
      in.mode = AEV_DEMAND_PEDAL;
      in.pedal = 0.3;
    }
    aev_powertrain_output o;
    double e_batt = 0.0, e_kin0 = 0.0;
    for (int k = 0; k < 1000; k++) {
      aev_powertrain_step(&v.pt, &s, &in, 0.1, &o);
      assert_true(o.motor_speed_radps <= w_max * (1.0 + 1e-9));
      assert_true(s.speed_mps <= v_max * (1.0 + 1e-9));
      if (k == 899) e_kin0 = s.speed_mps;
      if (k >= 900) e_batt += o.battery.power_w * 0.1;
    }
    /* held there, with regen (the battery is charged), reported */
    ASSERT_REL(s.speed_mps, v_max, 1e-6);
    ASSERT_REL(e_kin0, v_max, 1e-6);
    assert_true(o.flags & AEV_LIMIT_MOTOR_SPEED);
    assert_true(o.motor_torque_nm < 0.0);
    assert_true(e_batt < 0.0);
  }
}

static void test_top_speed(void **state) {
  (void)state;
  aev_vehicle v;
  aev_error err = {0};
  aev_topspeed_result r;
  paper_vehicle(&v);
  double gr = 4.5 / 0.284;
  double vt = aev_powertrain_top_speed_mps(&v.pt);
  /* power-limited: below the maximum motor speed (52.9 m/s) and above base */
  assert_true(vt < 8000.0 * RPM_RADPS / gr);
  assert_true(vt * gr > 75000.0 / 230.0);
  /* balance at the returned speed: envelope force vs road load */
  aev_road_load rl = aev_body_road_load(&v.pt.body, vt, 0.0);
  double f_env = aev_motor_max_torque_nm(&v.pt.motor, vt * gr) * gr * 0.9;
  ASSERT_NEAR(f_env - (rl.rolling_n + rl.aero_n), 0.0, 1.0);
  /* and the same independently: 75 kW * 0.9 = road(v) * v */
  ASSERT_NEAR(75000.0 * 0.9 / vt - road_n(&v, vt), 0.0, 1.0);
  ASSERT_NEAR(vt / KMH, 171.8, 0.2); /* 319 v + 0.4813 v^3 = 67500 */
  /* the speed up to which 0.01 m/s^2 is left (the coupling's speed cap):
   * surplus = m_eff * 0.01 there, and a little below the top speed (the
   * surplus falls at about 76 N per m/s: 15.8 N is 0.2 m/s) */
  double va = aev_powertrain_speed_for_accel_mps(&v.pt, 0.01);
  rl = aev_body_road_load(&v.pt.body, va, 0.0);
  f_env = aev_motor_max_torque_nm(&v.pt.motor, va * gr) * gr * 0.9;
  ASSERT_NEAR(f_env - (rl.rolling_n + rl.aero_n),
              0.01 * aev_body_inertial_mass_kg(&v.pt.body), 1e-6);
  assert_true(va < vt && va > vt - 0.3);
  assert_true(aev_powertrain_speed_for_accel_mps(&v.pt, 0.0) == vt);
  /* the PI driver asked for 200 km/h gets there within 0.5 %: near the top
   * the surplus falls at 76 N per m/s, time constant 1549 / 76 = 20 s;
   * 600 s leaves nothing of the approach. */
  aev_status st =
      aev_run_topspeed(&v, 200.0 * KMH, 0.1, 600.0, NULL, NULL, &r, &err);
  if (st != AEV_OK) print_error("topspeed: %s\n", err.message);
  assert_int_equal(st, AEV_OK);
  ASSERT_REL(r.top_speed_mps, vt, 5e-3);
  ASSERT_REL(r.analytic_top_speed_mps, vt, 0.0);
  assert_true(r.time_to_target_s < 0.0); /* 200 km/h is out of reach */
  assert_true(r.time_to_top_s > 0.0);
  /* A target within reach: the PI driver closes in from below and stays a
   * hair under 100 km/h for tens of seconds (within 0.01 km/h only after
   * 50 s); within 0.5 km/h it is reached, at 16.2 s (full power takes it
   * to 100 km/h in 9.5 s, the driver then eases off). */
  st = aev_run_topspeed(&v, 100.0 * KMH, 0.1, 60.0, NULL, NULL, &r, &err);
  assert_int_equal(st, AEV_OK);
  assert_true(r.top_speed_mps < 100.0 * KMH);
  assert_true(r.top_speed_mps > 99.5 * KMH);
  assert_true(r.time_to_target_s > 10.0 && r.time_to_target_s < 20.0);
}

/* ==== 15. limit names ==================================================== */

static void test_limit_format(void **state) {
  (void)state;
  char buf[128];
  assert_string_equal(
      aev_limit_format(AEV_LIMIT_TORQUE | AEV_LIMIT_SOC, buf, sizeof buf),
      "torque|soc");
  assert_true(aev_limit_format(AEV_LIMIT_TORQUE, buf, sizeof buf) == buf);
  assert_string_equal(aev_limit_format(0, buf, sizeof buf), "");
  assert_string_equal(aev_limit_format(AEV_LIMIT_PEDAL, buf, sizeof buf),
                      "pedal");
  assert_string_equal(aev_limit_format(AEV_LIMIT_TRACKING, buf, sizeof buf),
                      "tracking");
  assert_string_equal(aev_limit_format(0x3FFu, buf, sizeof buf),
                      "pedal|torque|motor_power|motor_speed|battery_power|"
                      "current|soc|regen|friction|tracking");
  /* small buffers: never written past size, always terminated */
  for (int size = 1; size <= 12; size++) {
    char small[16];
    memset(small, '#', sizeof small);
    aev_limit_format(AEV_LIMIT_TORQUE | AEV_LIMIT_SOC, small, size);
    assert_true(strlen(small) < (size_t)size);
    for (int i = size; i < (int)sizeof small; i++)
      assert_int_equal(small[i], '#');
    /* what is there is a prefix of whole names */
    assert_true(strncmp(small, "torque|soc", strlen(small)) == 0);
  }
  memset(buf, '#', 8);
  aev_limit_format(AEV_LIMIT_TORQUE | AEV_LIMIT_SOC, buf, 8);
  assert_string_equal(buf, "torque");
  memset(buf, '#', 8);
  aev_limit_format(AEV_LIMIT_TORQUE, buf, 0); /* nothing written */
  assert_int_equal(buf[0], '#');
}

/* ==== 16. standstill ===================================================== */

static void test_standstill(void **state) {
  (void)state;
  aev_vehicle v;
  aev_powertrain_state s;
  aev_powertrain_output o;
  paper_vehicle(&v);
  const double pedals[] = {0.0, -0.2, -1.0, -3.0};
  for (size_t i = 0; i < sizeof pedals / sizeof pedals[0]; i++) {
    state_at(&v, 0.0, &s);
    aev_powertrain_input in = pedal_input(pedals[i]);
    for (int k = 0; k < 10; k++) {
      aev_powertrain_step(&v.pt, &s, &in, 0.01, &o);
      assert_true(s.speed_mps == 0.0);
      assert_true(o.accel_mps2 == 0.0);
      assert_true(s.distance_m == 0.0);
      assert_true(o.battery.power_w == 0.0);
      assert_true(o.battery.current_a == 0.0);
      assert_true(o.wheel_force_n == 0.0);
      assert_true(o.friction_power_w == 0.0);
      assert_true(s.battery.soc == 0.9);
      ASSERT_FLAGS_CLEAR(o.flags, AEV_LIMIT_FRICTION);
      assert_int_equal(o.flags, 0);
    }
  }
  /* the exact driver asked to stay */
  state_at(&v, 0.0, &s);
  aev_powertrain_input in = accel_input(0.0);
  aev_powertrain_step(&v.pt, &s, &in, 0.01, &o);
  assert_true(s.speed_mps == 0.0);
  assert_true(o.battery.power_w == 0.0);
  assert_int_equal(o.flags, 0);
}

/* Five 1 s steps of each input standing on grade: the vehicle stays, the
 * friction brake at its 800 N (no work), the motor's wheel force and torque
 * as given, nothing drawn (a constant efficiency), no flag. */
static void holds_still(const aev_vehicle *v, aev_powertrain_input *ins, int n,
                        double grade, double wheel_n, double torque_nm) {
  aev_powertrain_state s;
  aev_powertrain_output o;
  for (int i = 0; i < n; i++) {
    ins[i].grade = grade;
    state_at(v, 0.0, &s);
    for (int k = 0; k < 5; k++) {
      aev_powertrain_step(&v->pt, &s, &ins[i], 1.0, &o);
      assert_true(s.speed_mps == 0.0);
      assert_true(s.distance_m == 0.0);
      ASSERT_NEAR(o.friction_force_n, 800.0, 1e-9);
      assert_true(o.friction_power_w == 0.0);
      ASSERT_REL(o.wheel_force_n, wheel_n, ROUNDING);
      ASSERT_REL(o.motor_torque_nm, torque_nm, ROUNDING);
      assert_true(o.battery.power_w == 0.0);
      assert_true(o.regen_power_w == 0.0);
      assert_int_equal(o.flags, 0);
    }
  }
}

/* The same hold with a loss model (100 W + 0.1 W/(N m)^2 T^2 + iron, which
 * is 0 at zero speed): the held torque costs its losses at stall. */
static void stall_cost(aev_vehicle *v, double grade, double torque_nm) {
  aev_powertrain_state s;
  aev_powertrain_output o;
  aev_powertrain_input in = accel_input(0.0);
  in.grade = grade;
  v->pt.motor.losses.enabled = 1;
  v->pt.motor.losses.fixed_w = 100.0;
  v->pt.motor.losses.copper_w_per_nm2 = 0.1;
  v->pt.motor.losses.iron_w_per_radps_k = 0.05;
  v->pt.motor.losses.iron_exponent = 1.5;
  state_at(v, 0.0, &s);
  aev_powertrain_step(&v->pt, &s, &in, 1.0, &o);
  assert_true(s.speed_mps == 0.0);
  ASSERT_REL(o.battery.power_w, 100.0 + 0.1 * torque_nm * torque_nm, 1e-9);
  assert_true(s.battery.soc < 0.9);
  assert_int_equal(o.flags, 0);
}

/* Standing on a downhill steeper than the friction brake holds (the paper
 * car's 800 N, about 7.5 %): the motor holds the rest at zero speed, so the
 * vehicle stays, with no flag, for the demand of the exact driver and of a
 * full brake pedal. The held torque returns nothing and costs the motor's
 * losses at stall (none with a constant efficiency). Beyond the friction
 * brake and the motor's peak torque together, the vehicle rolls, flagged. */
static void test_standstill_downhill_hold(void **state) {
  (void)state;
  aev_vehicle v;
  aev_powertrain_state s;
  aev_powertrain_output o;
  paper_vehicle(&v);
  const double grade = -0.10;
  aev_road_load rl = aev_body_road_load(&v.pt.body, 0.0, grade);
  double pull = -(rl.rolling_n + rl.aero_n + rl.grade_n);
  ASSERT_NEAR(pull, 1194.1, 0.1); /* 1549 g (sin - 0.021 cos) of 5.71 deg */
  double hold = pull - 800.0;
  aev_powertrain_input ins[2] = {accel_input(0.0), pedal_input(-1.0)};
  /* motor torque through the gear, generating direction: F r eta / G */
  double t = -hold * 0.284 * 0.9 / 4.5;
  holds_still(&v, ins, 2, grade, -hold, t);
  /* with a loss model the hold costs fixed + copper losses (no iron at
   * zero speed) */
  stall_cost(&v, grade, t);
  /* 40 %: the pull, 1549 g (0.371 - 0.021 * 0.928) = 5343 N, exceeds
   * 800 N + 230 N m * 4.5 / (0.9 * 0.284 m) = 4849 N: it rolls */
  paper_vehicle(&v);
  aev_powertrain_input steep = accel_input(0.0);
  steep.grade = -0.40;
  state_at(&v, 0.0, &s);
  aev_powertrain_step(&v.pt, &s, &steep, 1.0, &o);
  assert_true(s.speed_mps > 0.0);
  ASSERT_NEAR(o.friction_force_n, 800.0, 1e-9);
  ASSERT_REL(o.wheel_force_n, -(4849.3 - 800.0), 1e-4);
  ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_FRICTION);
}

/* With regen off the battery gains nothing, also where the standing hold's
 * torque turns: a pull beyond the friction brake and the motor at stall
 * (-40 %: 5345 N against 800 + 4049 N), or a brake pedal asking for less
 * than the pull (full pedal, 4647 N, on -35 %: 4717 N), sets the paper car
 * rolling within the step, and the held torque, generating, returned its
 * power to the battery: 525 W and 70 W in 1 s steps from rest. The drive
 * dissipates it (a loss, so the books close); with regen on it is regen. */
static void test_hold_no_charge_without_regen(void **state) {
  (void)state;
  aev_vehicle v;
  paper_vehicle(&v);
  const double grades[] = {-0.40, -0.35};
  aev_powertrain_input ins[2] = {accel_input(0.0), pedal_input(-1.0)};
  for (int regen = 0; regen < 2; regen++)
    for (int i = 0; i < 2; i++) {
      v.pt.brakes.regen_enabled = regen;
      aev_powertrain_state s;
      aev_powertrain_output o;
      state_at(&v, 0.0, &s);
      ins[i].grade = grades[i];
      aev_powertrain_step(&v.pt, &s, &ins[i], 1.0, &o);
      assert_true(s.speed_mps > 0.0);     /* it rolls */
      assert_true(o.wheel_force_n < 0.0); /* the motor holds its part */
      assert_true(o.motor_mech_power_w < 0.0);
      ASSERT_REL(o.motor_elec_power_w, o.motor_mech_power_w + o.motor_loss_w,
                 ROUNDING);
      assert_true(o.motor_loss_w >= 0.0);
      if (regen) {
        assert_true(o.battery.power_w < 0.0); /* regen, as before */
      } else {
        assert_true(o.battery.power_w >= 0.0);
        assert_true(o.regen_power_w == 0.0);
        assert_true(s.battery.soc <= v.pt.battery.soc_initial);
      }
    }
}

/* Standing on an uphill: the slope pulls back by its grade force less the
 * static rolling load. The friction brake holds up to its 800 N and the
 * motor the rest, a forward torque at stall, for the exact driver asked to
 * stay and for any brake or zero pedal; the holding force is reported. A
 * pull beyond both is flagged (the vehicle would roll back; the model keeps
 * it at rest). Before, the slope was held by nothing and nothing showed. */
/* A step asked to end at rest ends at rest (speed exactly 0), whatever
 * rounding does to v0 + a dt: a speed left a few ulp above 0 (1.7e-18 m/s
 * after 0.008 m/s in 1 s) was a vehicle still rolling, and on the flat the
 * motor then held its rolling resistance at stall for the whole stop (22.4
 * N m for the paper car; 252 W of losses for a loss-model car), depending
 * on the last bits of the speeds before the stop (found by comparing
 * coupled runs with their replays). Over 2000 start speeds, two steps
 * and a loss model: after the stop no torque, no loss, no battery power
 * but the auxiliaries'. */
static void test_stop_ends_at_rest(void **state) {
  (void)state;
  aev_vehicle v;
  aev_powertrain_state s;
  aev_powertrain_output o;
  paper_vehicle(&v);
  aev_motor_params lm; /* the paper motor with loss_motor's losses */
  loss_motor(&lm);
  v.pt.motor.losses = lm.losses;
  const double dts[] = {1.0, 0.1};
  for (int j = 0; j < 2; j++)
    for (int i = 1; i <= 1000; i++) {
      const double v0 = 0.0002 * i + 0.0001 * j; /* 0.0002 .. 0.2 m/s */
      state_at(&v, v0, &s);
      aev_powertrain_input stop = accel_input(-v0 / dts[j]);
      aev_powertrain_step(&v.pt, &s, &stop, dts[j], &o);
      assert_true(s.speed_mps == 0.0);
      aev_powertrain_input stay = accel_input(0.0);
      aev_powertrain_step(&v.pt, &s, &stay, dts[j], &o);
      assert_true(s.speed_mps == 0.0);
      assert_true(o.motor_torque_nm == 0.0);
      assert_true(o.motor_loss_w == 0.0);
      assert_true(o.wheel_force_n == 0.0);
      ASSERT_REL(o.battery.power_w, v.pt.auxiliary_power_w, ROUNDING);
    }
}

/* A stop step (the vehicle reaches rest within it and would reverse) splits
 * the braking that stops it, not the larger demand: the excess is not
 * applied at all. Before, the split was of the whole demand and the
 * friction brake gave its force back first, so the motor took more than
 * the share rule gives it: with a constant efficiency the step returned
 * 0.81 of the braking work instead of r = 0.5, and with a loss model, where
 * the share rule leaves the motor out (its losses exceed what it brakes),
 * the motor braked at a net draw from the bus (146 J over a UDDS, PI
 * driver, the paper car with the generic loss model). */
static void test_stop_step_split(void **state) {
  (void)state;
  aev_vehicle v;
  aev_powertrain_state s;
  aev_powertrain_output o;
  const double dt = 0.1;
  /* constant efficiency: 0.1 m/s, full brake pedal (4647 N); stopping takes
   * m v0 / dt - road = 1549 - 319 = 1230 N, of which the share 0.617 is
   * regen and the rest friction, within its 800 N: the return is r */
  paper_vehicle(&v);
  state_at(&v, 0.1, &s);
  aev_powertrain_input in = pedal_input(-1.0);
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  assert_true(s.speed_mps == 0.0);
  assert_true(o.friction_force_n > 0.0 && o.friction_force_n < 800.0);
  double braking_w = (-o.wheel_force_n + o.friction_force_n) * o.avg_speed_mps;
  ASSERT_REL(-o.motor_elec_power_w / braking_w, 0.5, 1e-9);
  /* a loss model, regen by efficiency and by share: over stop steps the
   * friction brake alone can end (stopping force <= 800 N), the motor
   * draws nothing to brake, and the books close */
  for (int k = 0; k < 2; k++) {
    paper_loss_vehicle(&v);
    if (k) {
      v.pt.brakes.regen_efficiency = 0.0;
      v.pt.brakes.regen_share = 1.0;
    }
    const double pedals[] = {-0.3, -0.6, -1.0};
    int n = 0;
    for (int i = 1; i <= 60; i++)
      for (size_t j = 0; j < sizeof pedals / sizeof pedals[0]; j++) {
        const double v0 = 0.001 * i; /* 0.001 .. 0.06 m/s */
        state_at(&v, v0, &s);
        in = pedal_input(pedals[j]);
        aev_powertrain_step(&v.pt, &s, &in, dt, &o);
        assert_true(s.speed_mps == 0.0);
        n++;
        assert_true(o.motor_elec_power_w <= 0.0);
        ASSERT_NEAR(o.battery.power_w, o.motor_elec_power_w + o.aux_power_w,
                    1e-9);
        ASSERT_FLAGS_CLEAR(o.flags, AEV_LIMIT_ANY);
      }
    assert_int_equal(n, 180);
  }
}

/* With a loss model and the battery's current limit binding, the traction
 * limit is the largest force the battery allows: the step asked for the
 * acceleration limit SUMO is given delivers it, at the battery's full
 * discharge power, and full pedal or a larger ask gets the same, not
 * less. Before, the efficiency fixed point could stop below that force
 * (it takes the efficiency at the force before it): full pedal and the
 * limit fell 1-5 % short in 0-100 km/h, and asking more gave less. */
static void test_battery_bound_traction_is_the_largest(void **state) {
  (void)state;
  aev_vehicle v;
  paper_loss_vehicle(&v);
  v.pt.battery.max_discharge_current_a = 150.0; /* 54 kW of its 75 kW */
  const double dt = 0.1, speeds[] = {15.0, 20.0, 25.0, 30.0};
  for (int i = 0; i < 4; i++) {
    aev_powertrain_state s;
    state_at(&v, speeds[i], &s);
    double amax, dmax, max_dis, max_chg;
    uint32_t fd, fc;
    aev_powertrain_accel_limits(&v.pt, &s, 0.0, dt, 0, &amax, &dmax);
    aev_battery_power_limits(&v.pt.battery, &s.battery, dt, &max_dis, &max_chg,
                             &fd, &fc);
    aev_powertrain_state s1 = s;
    aev_powertrain_input ask = accel_input(amax);
    aev_powertrain_output o;
    aev_powertrain_step(&v.pt, &s1, &ask, dt, &o);
    ASSERT_REL(o.accel_mps2, amax, 1e-9);
    ASSERT_FLAGS_CLEAR(o.flags, AEV_LIMIT_TRACKING);
    /* the battery gives all it can: the current limit is what binds */
    ASSERT_REL(o.battery.power_w, max_dis, 1e-6);
    const aev_powertrain_input more[2] = {accel_input(amax + 1.0),
                                          pedal_input(1.0)};
    for (int j = 0; j < 2; j++) {
      s1 = s;
      aev_powertrain_step(&v.pt, &s1, &more[j], dt, &o);
      ASSERT_REL(o.accel_mps2, amax, 1e-9);
      ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_CURRENT);
    }
  }
}

/* On a downhill that would carry the vehicle past the motor's maximum
 * speed, the acceleration limit is what the step's overspeed hold lets it
 * gain: asked for, it is delivered and flagged motor_speed, not tracking.
 * Before, the limit gave the road's pull (0.554 m/s2 at the hold speed,
 * where the step gives 0), so SUMO's every step there was a tracking miss;
 * and above the maximum speed it gave the road's pull where the step
 * brakes. */
/* A braking step whose motor would draw from the bus (a loss model at low
 * speed, the friction brake saturated on a steep downhill) at or just above
 * the SoC floor: the battery cannot give that draw, so the motor does not
 * brake, and the books close (terminal = motor + auxiliaries). Before, the
 * battery cut its current while the motor kept its force: 6.7 kW out of
 * nothing in the probe that found it. Mid-window the motor still brakes. */
static void test_braking_draw_at_the_floor(void **state) {
  (void)state;
  aev_vehicle v;
  paper_loss_vehicle(&v);
  const double floor = v.pt.battery.soc_min;
  const double socs[] = {0.5, floor + 1e-7, floor};
  for (int i = 0; i < 3; i++) {
    aev_powertrain_state s;
    state_at(&v, 1.2, &s);
    s.battery.soc = socs[i];
    aev_powertrain_input in = accel_input(-9.5);
    in.grade = -0.25;
    aev_powertrain_output o;
    aev_powertrain_step(&v.pt, &s, &in, 0.1, &o);
    ASSERT_NEAR(o.battery.power_w, o.motor_elec_power_w + o.aux_power_w,
                1e-9 * (1.0 + fabs(o.battery.power_w)));
    if (i == 0) {
      assert_true(o.motor_elec_power_w > 0.0); /* brakes at a net draw */
      assert_true(o.wheel_force_n < 0.0);
    } else {
      assert_true(o.wheel_force_n == 0.0);
      ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_SOC | AEV_LIMIT_FRICTION);
    }
  }
}

/* At the SoC floor (no traction) the acceleration limit is the road's own
 * pull; asked for, it is delivered and not a tracking miss. Before, the
 * demand came out a few 1e-13 N above 0 and 6.8 % of such steps were
 * flagged tracking, inflating the time at a limit of SUMO runs that drive
 * on an empty battery. */
static void test_accel_limit_at_the_floor_is_met(void **state) {
  (void)state;
  aev_vehicle v;
  paper_vehicle(&v);
  int n = 0;
  for (int i = 0; i < 40; i++)
    for (int j = -3; j <= 3; j++) {
      aev_powertrain_state s;
      state_at(&v, 2.0 + 1.2 * i, &s);
      s.battery.soc = v.pt.battery.soc_min;
      const double grade = 0.1 * j + 0.013 * i / 40.0;
      double amax, dmax;
      aev_powertrain_accel_limits(&v.pt, &s, grade, 0.1, 0, &amax, &dmax);
      aev_powertrain_input ask = accel_input(amax);
      ask.grade = grade;
      aev_powertrain_output o;
      aev_powertrain_step(&v.pt, &s, &ask, 0.1, &o);
      if (s.speed_mps <= 0.0) continue; /* stopped within the step */
      n++;
      ASSERT_NEAR(o.accel_mps2, amax, 1e-9);
      ASSERT_FLAGS_CLEAR(o.flags, AEV_LIMIT_TRACKING);
    }
  assert_true(n > 200);
}

/* One step from speed v0 asked for the acceleration limit it reports
 * there; the limit is returned, the step's output in *o. */
static double step_at_accel_limit(const aev_vehicle *v, double v0, double grade,
                                  double dt, aev_powertrain_state *s,
                                  aev_powertrain_output *o) {
  state_at(v, v0, s);
  double amax, dmax;
  aev_powertrain_accel_limits(&v->pt, s, grade, dt, 0, &amax, &dmax);
  aev_powertrain_input ask = accel_input(amax);
  ask.grade = grade;
  aev_powertrain_step(&v->pt, s, &ask, dt, o);
  return amax;
}

static void test_accel_limit_at_the_hold_speed(void **state) {
  (void)state;
  aev_vehicle v;
  paper_vehicle(&v);
  v.pt.transmission.gear_ratio = 9.0;
  const double grade = -0.10, dt = 0.1;
  const double v_max = v.pt.motor.max_speed_radps * v.pt.body.wheel_radius_m /
                       v.pt.transmission.gear_ratio;
  const double offsets[] = {-0.05, -1e-6, 0.0}; /* v0 - v_max */
  aev_powertrain_state s;
  aev_powertrain_output o;
  for (int i = 0; i < 3; i++) {
    double amax =
        step_at_accel_limit(&v, v_max + offsets[i], grade, dt, &s, &o);
    ASSERT_NEAR(o.accel_mps2, amax, 1e-9);
    ASSERT_NEAR(amax, -offsets[i] / dt, 1e-6); /* to the hold speed */
    ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_MOTOR_SPEED);
    ASSERT_FLAGS_CLEAR(o.flags, AEV_LIMIT_TRACKING);
    assert_true(s.speed_mps <= v_max);
  }
  /* 1 m/s above it (a start there), more than the brakes take off in a
   * step: the limit is the brakes' rating at v0, which the step meets to
   * 0.01 m/s2 (its regen is at the step's mean speed) */
  double amax = step_at_accel_limit(&v, v_max + 1.0, grade, dt, &s, &o);
  assert_true(amax < -1.0);
  ASSERT_NEAR(o.accel_mps2, amax, 0.01);
}

static void test_standstill_uphill_hold(void **state) {
  (void)state;
  aev_vehicle v;
  aev_powertrain_state s;
  aev_powertrain_output o;
  paper_vehicle(&v);
  const double grade = 0.10;
  aev_road_load rl = aev_body_road_load(&v.pt.body, 0.0, grade);
  double back = rl.grade_n - rl.rolling_n;
  ASSERT_NEAR(back, 1194.1, 0.1); /* 1549 g (sin - 0.021 cos) of 5.71 deg */
  double hold = back - 800.0;
  aev_powertrain_input ins[3] = {accel_input(0.0), pedal_input(-1.0),
                                 pedal_input(0.0)};
  /* motor torque through the gear, motoring: F r / (G eta) */
  double t = hold * 0.284 / (4.5 * 0.9);
  holds_still(&v, ins, 3, grade, hold, t);
  /* a gentle slope: the friction brake alone, no torque */
  aev_powertrain_input gentle = accel_input(0.0);
  gentle.grade = 0.05;
  rl = aev_body_road_load(&v.pt.body, 0.0, gentle.grade);
  state_at(&v, 0.0, &s);
  aev_powertrain_step(&v.pt, &s, &gentle, 1.0, &o);
  ASSERT_REL(o.friction_force_n, rl.grade_n - rl.rolling_n, ROUNDING);
  assert_true(o.wheel_force_n == 0.0);
  assert_int_equal(o.flags, 0);
  /* with a loss model the motor's part costs fixed + copper at stall */
  stall_cost(&v, grade, t);
  /* 35 %: the pull, 1549 g (0.330 - 0.021 * 0.944) = 4717 N, exceeds
   * 800 N + 230 N m * 4.5 * 0.9 / 0.284 m = 4080 N: flagged, held at rest
   * with the friction brake and the motor's peak torque */
  paper_vehicle(&v);
  aev_powertrain_input steep = accel_input(0.0);
  steep.grade = 0.35;
  state_at(&v, 0.0, &s);
  aev_powertrain_step(&v.pt, &s, &steep, 1.0, &o);
  assert_true(s.speed_mps == 0.0);
  ASSERT_NEAR(o.friction_force_n, 800.0, 1e-9);
  ASSERT_REL(o.wheel_force_n, 230.0 * 4.5 * 0.9 / 0.284, 1e-9);
  ASSERT_FLAGS_SET(o.flags,
                   AEV_LIMIT_FRICTION | AEV_LIMIT_TORQUE | AEV_LIMIT_TRACKING);
  /* with the traction cut (an empty battery) only the friction brake */
  steep.grade = 0.10;
  steep.traction_cut = 1;
  state_at(&v, 0.0, &s);
  aev_powertrain_step(&v.pt, &s, &steep, 1.0, &o);
  ASSERT_NEAR(o.friction_force_n, 800.0, 1e-9);
  assert_true(o.wheel_force_n == 0.0);
  ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_FRICTION);
}

/* A vehicle past the motor's maximum speed (a downhill the 800 N friction
 * brake cannot hold): the motor still brakes, within its regen envelope at
 * that speed (its power limit over the speed), and the step is flagged
 * motor_speed. Before, regen fell to 0 as the speed crossed the maximum
 * and the vehicle ran away faster, with no motor_speed flag. */
static void test_overspeed_still_brakes(void **state) {
  (void)state;
  aev_vehicle v;
  aev_powertrain_state s;
  aev_powertrain_output o;
  paper_vehicle(&v);
  double v_max = v.pt.motor.max_speed_radps * 0.284 / 4.5; /* 52.9 m/s */
  aev_powertrain_input in = accel_input(0.0);
  in.grade = -0.20;
  state_at(&v, 1.05 * v_max, &s);
  aev_powertrain_step(&v.pt, &s, &in, 0.1, &o);
  assert_true(o.wheel_force_n < 0.0);
  /* the envelope's power over the step-average speed, at the wheels */
  double f_env = v.pt.motor.regen_max_power_w / (0.9 * o.avg_speed_mps);
  if (230.0 * 4.5 / (0.9 * 0.284) < f_env) f_env = 230.0 * 4.5 / (0.9 * 0.284);
  ASSERT_REL(-o.wheel_force_n, f_env, 1e-9);
  ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_MOTOR_SPEED | AEV_LIMIT_FRICTION);
  assert_true(o.regen_power_w > 0.0);
  /* below the maximum a held descent is not flagged motor_speed by the
   * end-of-step check */
  in.grade = -0.02;
  state_at(&v, 30.0, &s);
  aev_powertrain_step(&v.pt, &s, &in, 0.1, &o);
  assert_false(o.flags & AEV_LIMIT_MOTOR_SPEED);
}

/* At the SoC floor the auxiliaries run on what regen gives before they are
 * cut; a cut is flagged with the battery limit (soc). Before, regen power
 * charged the battery while the auxiliaries went short, unflagged. */
static void test_aux_at_floor_use_regen(void **state) {
  (void)state;
  aev_vehicle v;
  aev_powertrain_state s;
  aev_powertrain_output o;
  paper_vehicle(&v);
  v.pt.auxiliary_power_w = 3000.0;
  aev_powertrain_input in = pedal_input(-0.05); /* light braking */
  state_at(&v, 15.0, &s);
  s.battery.soc = v.pt.battery.soc_min;
  aev_powertrain_step(&v.pt, &s, &in, 0.1, &o);
  double regen_bus = -o.motor_elec_power_w;
  assert_true(regen_bus > 100.0 && regen_bus < 3000.0);
  ASSERT_REL(o.aux_power_w, regen_bus, 1e-12);
  ASSERT_NEAR(o.battery.power_w, 0.0, 1e-9);
  ASSERT_FLAGS_SET(o.flags, AEV_LIMIT_SOC);
  assert_true(s.battery.soc >= v.pt.battery.soc_min);
  /* enough regen: the auxiliaries get all, the rest charges, no flag */
  v.pt.auxiliary_power_w = 50.0;
  state_at(&v, 15.0, &s);
  s.battery.soc = v.pt.battery.soc_min;
  aev_powertrain_step(&v.pt, &s, &in, 0.1, &o);
  assert_true(o.aux_power_w == 50.0);
  assert_true(o.battery.power_w < 0.0);
  assert_false(o.flags & AEV_LIMIT_SOC);
}

/* With a loss model and the paper's regen efficiency r, the share is
 * iterated until the regen force is settled, so a step whose friction brake
 * takes part returns r of the braking work to the bus (to 1e-6 here); three
 * passes had left up to 2 % at light braking, where eta_m moves fast with
 * the torque. */
static void test_regen_efficiency_with_loss_model(void **state) {
  (void)state;
  const double pedals[] = {-0.03, -0.05, -0.1, -0.15, -0.2};
  for (size_t i = 0; i < sizeof pedals / sizeof pedals[0]; i++) {
    aev_vehicle v;
    aev_powertrain_state s;
    aev_powertrain_output o;
    paper_vehicle(&v);
    aev_motor_losses_generic(230.0, 75000.0, 1.0, 0.0, 1, &v.pt.motor.losses);
    aev_powertrain_input in = pedal_input(pedals[i]);
    state_at(&v, 12.0, &s);
    aev_powertrain_step(&v.pt, &s, &in, 0.1, &o);
    double braking_w =
        (-o.wheel_force_n + o.friction_force_n) * o.avg_speed_mps;
    assert_true(o.friction_force_n > 0.0);
    assert_int_equal(o.flags & AEV_LIMIT_ANY, 0);
    ASSERT_NEAR(-o.motor_elec_power_w / braking_w, 0.5, 1e-6);
  }
}

/* Two drive units: below one unit's peak torque the cheaper of one unit
 * alone and both at half the torque, by hand. */
static void test_loss_model_two_units(void **state) {
  (void)state;
  aev_motor_params m;
  memset(&m, 0, sizeof m);
  m.max_torque_nm = 400.0;
  m.losses.enabled = 1;
  m.losses.fixed_w = 200.0;
  m.losses.copper_w_per_nm2 = 0.02;
  m.losses.iron_w_per_radps_k = 0.1;
  m.losses.iron_exponent = 1.0;
  m.losses.units = 2;
  double w = 500.0; /* iron of the pair 50 W */
  /* 50 N m: one unit 100 + 2 * 0.02 * 2500 + 25 = 225 W; both 200 + 50 +
   * 50 = 300 W: one unit */
  ASSERT_NEAR(aev_motor_loss_w(&m, 50.0, w), 225.0, 1e-12);
  /* 150 N m: one 100 + 900 + 25 = 1025; both 200 + 450 + 50 = 700: both */
  ASSERT_NEAR(aev_motor_loss_w(&m, 150.0, w), 700.0, 1e-12);
  /* above one unit's 200 N m both must work: 200 + 0.02 * 62500 + 50 */
  ASSERT_NEAR(aev_motor_loss_w(&m, 250.0, w), 1500.0, 1e-12);
  m.losses.units = 1;
  ASSERT_NEAR(aev_motor_loss_w(&m, 50.0, w), 300.0, 1e-12);
}

/* Regression: at low speed the loss model can eat the whole regen power
 * (generating efficiency 0); braking then falls to the friction brake
 * instead of dividing by that efficiency (which made the speed NaN). */
static void test_loss_model_light_braking(void **state) {
  (void)state;
  for (int k = 0; k < 2; k++) {
    aev_vehicle v;
    paper_vehicle(&v);
    aev_motor_losses_generic(230.0, 75000.0, 1.0, 0.0, 1, &v.pt.motor.losses);
    v.pt.brakes.regen_efficiency = k ? 0.5 : 0.0;
    aev_powertrain_state s = {0};
    s.speed_mps = 0.5;
    s.battery.soc = 0.9;
    aev_powertrain_input in = {0};
    in.mode = AEV_DEMAND_PEDAL;
    in.pedal = -0.05;
    aev_powertrain_output o;
    aev_powertrain_step(&v.pt, &s, &in, 0.1, &o);
    assert_true(isfinite(s.speed_mps));
    assert_true(s.speed_mps < 0.5 && s.speed_mps >= 0.0);
    assert_true(o.friction_force_n > 0.0);
    assert_true(o.battery.power_w >= 0.0); /* nothing came back */
  }
}

/* The paper vehicle with the generic loss model at nominal scale and regen
 * by a share of the braking force (all of it), as vehicles/epa-generic.xml
 * brakes. */
static void loss_share_vehicle(aev_vehicle *v) {
  paper_vehicle(v);
  aev_motor_losses_generic(230.0, 75000.0, 1.0, 0.0, 1, &v->pt.motor.losses);
  v->pt.brakes.regen_efficiency = 0.0;
  v->pt.brakes.regen_share = 1.0;
}

/* In the regen fade the motor brakes a share of the demand, and whether it
 * brakes at all (its losses may eat the power) is judged at the force that
 * share gives, so what reaches the bus is continuous in the speed: where
 * the motor's efficiency reaches 0 the regen power has fallen to 0. Before,
 * the first pass took the efficiency at the whole braking torque (here
 * 1.9 times the faded share's), which reaches 0 at a higher speed, and
 * the regen power jumped from 0 to 649 W at 1.2767 m/s (-2 m/s^2, the
 * paper car with the generic loss model, regen_share 1, fade 0.5-2 m/s,
 * a 15 kN friction brake). Neighbouring speeds 0.1 mm/s apart here differ
 * by at most 0.4 W. */
static void test_regen_share_continuous_in_fade(void **state) {
  (void)state;
  aev_vehicle v;
  loss_share_vehicle(&v);
  set_regen_fade(&v, 0.5, 2.0); /* as vehicles/epa-generic.xml's */
  v.pt.brakes.max_friction_force_n = 15000.0;
  const double decels[] = {1.5, 2.0, 3.0};
  for (size_t k = 0; k < sizeof decels / sizeof decels[0]; k++) {
    double prev = 0.0, worst = 0.0;
    for (int i = 0; i <= 15000; i++) {
      aev_powertrain_state s;
      state_at(&v, 0.5 + 1e-4 * i, &s);
      aev_powertrain_input in = accel_input(-decels[k]);
      aev_powertrain_output o;
      aev_powertrain_step(&v.pt, &s, &in, 0.1, &o);
      ASSERT_NEAR(o.accel_mps2, -decels[k], 1e-9);
      double bus_w = -o.motor_elec_power_w;
      if (i > 0 && fabs(bus_w - prev) > worst) worst = fabs(bus_w - prev);
      prev = bus_w;
    }
    assert_true(worst < 2.0);
  }
}

/* The battery's limits bind with the loss model: the step keeps what the
 * motor and auxiliaries ask of the battery within what it can give and
 * take, so the battery never has to cut the current (which would lose
 * energy from the books). Found by review: the closed forms took the
 * efficiency at one operating point and stopped there. */
static void test_battery_limits_loss_model(void **state) {
  (void)state;
  aev_vehicle v;
  loss_share_vehicle(&v);
  v.pt.battery.internal_resistance_ohm = 0.1;
  v.pt.auxiliary_power_w = 300.0;
  const double dt = 0.1;
  /* drive: 40 m/s, full pedal, 85 A */
  v.pt.battery.max_discharge_current_a = 85.0;
  aev_powertrain_state s = {0};
  s.speed_mps = 40.0;
  s.battery.soc = 0.5;
  double dis_w, chg_w;
  uint32_t fd, fc;
  aev_battery_power_limits(&v.pt.battery, &s.battery, dt, &dis_w, &chg_w, &fd,
                           &fc);
  aev_powertrain_input in = {0};
  in.mode = AEV_DEMAND_PEDAL;
  in.pedal = 1.0;
  aev_powertrain_output o;
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  double asked = o.motor_elec_power_w + o.aux_power_w;
  assert_true(o.flags & AEV_LIMIT_CURRENT);
  assert_true(asked <= dis_w * (1.0 + 1e-9));
  ASSERT_REL(asked, dis_w, 1e-6); /* and it uses what there is */
  ASSERT_REL(o.battery.power_w, asked, 1e-9);
  /* regen: 9.5 m/s, full brake, 50 A of charge (the torque limit alone
   * would return 27.8 kW) */
  v.pt.battery.max_charge_current_a = 50.0;
  s.speed_mps = 9.5;
  s.battery.soc = 0.5;
  aev_battery_power_limits(&v.pt.battery, &s.battery, dt, &dis_w, &chg_w, &fd,
                           &fc);
  in.pedal = -1.0;
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  asked = o.motor_elec_power_w + o.aux_power_w;
  assert_true(o.flags & AEV_LIMIT_REGEN);
  assert_true(-asked <= chg_w * (1.0 + 1e-9));
  ASSERT_REL(-asked, chg_w, 1e-6);
  ASSERT_REL(o.battery.power_w, asked, 1e-9);
  assert_true(o.friction_force_n > 0.0); /* friction took the rest */
  /* the same through a steep efficiency map (0.3 to 0.95 over torque) */
  paper_vehicle(&v);
  aev_efficiency_map *m = &v.pt.motor.map;
  m->n_torque = 2;
  m->n_speed = 2;
  m->torque_nm[0] = 0.0;
  m->torque_nm[1] = 230.0;
  m->speed_radps[0] = 0.0;
  m->speed_radps[1] = 840.0;
  m->eff[0][0] = m->eff[0][1] = 0.3;
  m->eff[1][0] = m->eff[1][1] = 0.95;
  v.pt.battery.max_discharge_current_a = 10.0;
  s.speed_mps = 10.0;
  s.battery.soc = 0.5;
  aev_battery_power_limits(&v.pt.battery, &s.battery, dt, &dis_w, &chg_w, &fd,
                           &fc);
  in.pedal = 1.0;
  aev_powertrain_step(&v.pt, &s, &in, dt, &o);
  assert_true(o.motor_elec_power_w <= dis_w * (1.0 + 1e-9));
  ASSERT_REL(o.motor_elec_power_w, dis_w, 1e-6);
}

/* A traction step that cannot keep the vehicle moving (it stops within the
 * step and is held) is averaged at v0 / 2: the battery limit holds there
 * too. The paper vehicle at 1 m/s on a 40 % climb, full pedal, 5 A. */
static void test_battery_limit_stopping_step(void **state) {
  (void)state;
  aev_vehicle v;
  paper_vehicle(&v);
  v.pt.battery.max_discharge_current_a = 5.0; /* 1.8 kW at 360 V */
  aev_powertrain_state s = {0};
  s.speed_mps = 1.0;
  s.battery.soc = 0.5;
  aev_powertrain_input in = {0};
  in.mode = AEV_DEMAND_PEDAL;
  in.pedal = 1.0;
  in.grade = 0.4;
  aev_powertrain_output o;
  aev_powertrain_step(&v.pt, &s, &in, 1.0, &o);
  assert_true(o.speed_mps == 0.0);
  ASSERT_REL(o.avg_speed_mps, 0.5, ROUNDING);
  assert_true(o.motor_elec_power_w <= 1800.0 * (1.0 + 1e-9));
  ASSERT_REL(o.motor_elec_power_w, 1800.0, 1e-6);
  ASSERT_REL(o.battery.power_w, o.motor_elec_power_w, 1e-9);
  assert_true(o.flags & AEV_LIMIT_CURRENT);
}

/* Regen at its limit with the friction brake making up the rest meets the
 * imposed motion: `regen` is flagged, `tracking` is not. */
static void test_regen_limit_not_tracking(void **state) {
  (void)state;
  aev_vehicle v;
  paper_vehicle(&v);
  v.pt.battery.max_charge_current_a = 5.0;
  aev_powertrain_state s = {0};
  s.speed_mps = 10.0;
  s.battery.soc = 0.5;
  aev_powertrain_input in = {0};
  in.mode = AEV_DEMAND_ACCEL;
  in.accel_mps2 = -0.6;
  aev_powertrain_output o;
  aev_powertrain_step(&v.pt, &s, &in, 0.1, &o);
  ASSERT_REL(o.accel_mps2, -0.6, 1e-12);
  assert_true(o.flags & AEV_LIMIT_REGEN);
  assert_false(o.flags & AEV_LIMIT_TRACKING);
  assert_true(o.friction_force_n > 0.0);
  /* asked for more than regen and friction together: tracking */
  in.accel_mps2 = -3.0;
  s.speed_mps = 10.0;
  aev_powertrain_step(&v.pt, &s, &in, 0.1, &o);
  assert_true(o.flags & AEV_LIMIT_FRICTION);
  assert_true(o.flags & AEV_LIMIT_TRACKING);
}

/* In the regen fade the step lets the motor take what the friction brake
 * cannot; the deceleration limit given to SUMO says the same: asking a
 * step for exactly that deceleration gets it. */
static void test_decel_limit_in_fade(void **state) {
  (void)state;
  aev_vehicle v;
  loss_share_vehicle(&v);
  set_regen_fade(&v, 0.5, 2.0); /* as vehicles/epa-generic.xml's */
  const double dt = 0.01;
  const double speeds[] = {0.8, 1.0, 1.5, 3.0};
  for (size_t i = 0; i < sizeof speeds / sizeof speeds[0]; i++) {
    aev_powertrain_state s = {0};
    s.speed_mps = speeds[i];
    s.battery.soc = 0.5;
    double amax, dmax;
    aev_powertrain_accel_limits(&v.pt, &s, 0.0, dt, 0, &amax, &dmax);
    assert_true(dmax > 800.0 / v.pt.body.mass_kg); /* regen counted */
    aev_powertrain_input in = {0};
    in.mode = AEV_DEMAND_ACCEL;
    in.accel_mps2 = -dmax;
    aev_powertrain_output o;
    aev_powertrain_step(&v.pt, &s, &in, dt, &o);
    ASSERT_REL(o.accel_mps2, -dmax, 1e-6);
    assert_false(o.flags & AEV_LIMIT_TRACKING);
  }
}

/* Below the fade's low end the motor does not brake, so the deceleration
 * limit a moving vehicle reports there is the friction brake's and the
 * road's, unless they stop it within the step (then any deceleration
 * beyond is met by the stop): asked for, a step delivers it. Before, the
 * limit counted the regen of the 1 m/s rating: the paper car with the
 * generic loss model and a 0.5-2 m/s fade reported 3.3 m/s^2 at 0.05-0.5
 * m/s with dt 0.01 and got 0.72 (800 N of friction and the rolling load);
 * vehicles/epa-generic.xml 13.1 against 8.2 m/s^2 below dt 0.061 s. */
static void test_decel_limit_below_fade(void **state) {
  (void)state;
  aev_vehicle v;
  loss_share_vehicle(&v);
  set_regen_fade(&v, 0.5, 2.0); /* as vehicles/epa-generic.xml's */
  const double dts[] = {0.01, 0.03, 0.1, 1.0};
  for (size_t j = 0; j < sizeof dts / sizeof dts[0]; j++)
    for (int i = 1; i <= 50; i++) {
      aev_powertrain_state s;
      state_at(&v, 0.01 * i, &s); /* 0.01 .. 0.5 m/s */
      double amax, dmax;
      aev_powertrain_accel_limits(&v.pt, &s, 0.0, dts[j], 0, &amax, &dmax);
      aev_powertrain_input in = accel_input(-dmax);
      aev_powertrain_output o;
      aev_powertrain_step(&v.pt, &s, &in, dts[j], &o);
      if (s.speed_mps == 0.0)
        assert_true(0.01 * i / dts[j] <= dmax * (1.0 + 1e-12)); /* a stop */
      else
        ASSERT_REL(o.accel_mps2, -dmax, 1e-9);
      ASSERT_FLAGS_CLEAR(o.flags, AEV_LIMIT_TRACKING);
    }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_driver_proportional),
      cmocka_unit_test(test_driver_integral),
      cmocka_unit_test(test_driver_clamp),
      cmocka_unit_test(test_driver_antiwindup),
      cmocka_unit_test(test_driver_antiwindup_edge),
      cmocka_unit_test(test_driver_feedforward),
      cmocka_unit_test(test_motor_envelope),
      cmocka_unit_test(test_efficiency_map),
      cmocka_unit_test(test_loss_model),
      cmocka_unit_test(test_loss_model_light_braking),
      cmocka_unit_test(test_loss_model_two_units),
      cmocka_unit_test(test_loss_model_generic),
      cmocka_unit_test(test_loss_model_generic_units_reference),
      cmocka_unit_test(test_transmission),
      cmocka_unit_test(test_body_rolling),
      cmocka_unit_test(test_body_aero),
      cmocka_unit_test(test_body_grade),
      cmocka_unit_test(test_body_coastdown),
      cmocka_unit_test(test_body_coastdown_negative_b),
      cmocka_unit_test(test_battery_constant_power),
      cmocka_unit_test(test_battery_resistance),
      cmocka_unit_test(test_battery_power_limit),
      cmocka_unit_test(test_battery_current_limit),
      cmocka_unit_test(test_battery_soc_floor),
      cmocka_unit_test(test_battery_soc_ceiling),
      cmocka_unit_test(test_battery_coulombic),
      cmocka_unit_test(test_battery_ocv_table),
      cmocka_unit_test(test_coastdown),
      cmocka_unit_test(test_full_throttle_constant_torque),
      cmocka_unit_test(test_exact_driver),
      cmocka_unit_test(test_regen_split),
      cmocka_unit_test(test_regen_share),
      cmocka_unit_test(test_udds_regen_off_soc_monotone),
      cmocka_unit_test(test_udds_tiny_battery),
      cmocka_unit_test(test_traction_cut),
      cmocka_unit_test(test_accel_limits),
      cmocka_unit_test(test_decel_limit_holds_over_a_stop),
      cmocka_unit_test(test_battery_limits_loss_model),
      cmocka_unit_test(test_battery_limit_stopping_step),
      cmocka_unit_test(test_regen_limit_not_tracking),
      cmocka_unit_test(test_decel_limit_in_fade),
      cmocka_unit_test(test_decel_limit_below_fade),
      cmocka_unit_test(test_regen_share_continuous_in_fade),
      cmocka_unit_test(test_regen_full_battery_flags),
      cmocka_unit_test(test_motor_overspeed_downhill),
      cmocka_unit_test(test_top_speed),
      cmocka_unit_test(test_limit_format),
      cmocka_unit_test(test_standstill),
      cmocka_unit_test(test_standstill_downhill_hold),
      cmocka_unit_test(test_hold_no_charge_without_regen),
      cmocka_unit_test(test_standstill_uphill_hold),
      cmocka_unit_test(test_stop_ends_at_rest),
      cmocka_unit_test(test_stop_step_split),
      cmocka_unit_test(test_battery_bound_traction_is_the_largest),
      cmocka_unit_test(test_accel_limit_at_the_hold_speed),
      cmocka_unit_test(test_braking_draw_at_the_floor),
      cmocka_unit_test(test_accel_limit_at_the_floor_is_met),
      cmocka_unit_test(test_overspeed_still_brakes),
      cmocka_unit_test(test_aux_at_floor_use_regen),
      cmocka_unit_test(test_regen_efficiency_with_loss_model),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
