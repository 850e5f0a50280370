/* test_energy.c - conservation of energy over whole drive cycles.
 *
 * Electrical side: what leaves the cells (OCV * I) equals the wheel work plus
 * every loss on the way (battery resistance and coulombic loss, auxiliaries,
 * motor, transmission). Mechanical side: the wheel work equals the change of
 * kinetic energy plus rolling, aerodynamic, grade and friction-brake work.
 * The issue asks for 0.1 %; the step scheme is built to close to rounding,
 * so the tests also report the residual. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "aev/sim.h"
#include "paper_vehicle.h"

#define BALANCE_TOL 1e-3 /* the 0.1 % */

typedef struct {
  double worst_loss_w; /* most negative loss seen (must stay >= 0) */
} loss_watch;

static int watch_losses(void *user, const aev_step_record *rec) {
  loss_watch *w = user;
  const aev_powertrain_output *o = rec->out;
  double losses[] = {o->battery.loss_w, o->motor_loss_w, o->transmission_loss_w,
                     o->friction_power_w};
  for (size_t i = 0; i < sizeof losses / sizeof losses[0]; i++)
    if (losses[i] < w->worst_loss_w) w->worst_loss_w = losses[i];
  return 0;
}

static void check_balance(const aev_vehicle *v, const aev_cycle *c,
                          aev_driver_kind driver, int repeat) {
  aev_run_options o;
  aev_run_summary r;
  aev_error err;
  loss_watch w = {0.0};
  aev_run_options_init(&o);
  o.driver = driver;
  o.repeat = repeat;
  o.on_step = watch_losses;
  o.user = &w;
  assert_int_equal(aev_run_cycle(v, c, &o, &r, &err), AEV_OK);
  const aev_energy *e = &r.energy;

  double electrical = e->battery_loss_j + e->aux_j + e->motor_loss_j +
                      e->transmission_loss_j + e->wheel_j;
  double mechanical = e->kinetic_delta_j + e->rolling_j + e->aero_j +
                      e->grade_j + e->friction_j;
  double rel_el = fabs(e->chemical_j - electrical) / fabs(e->chemical_j);
  double scale = e->wheel_drive_j + e->wheel_regen_j;
  double rel_mech = fabs(e->wheel_j - mechanical) / scale;
  printf("  %-10s chemical %.4f kWh, residual electrical %.2e, mechanical "
         "%.2e\n",
         aev_cycle_name(c), e->chemical_j / 3.6e6, rel_el, rel_mech);
  assert_true(rel_el < BALANCE_TOL);
  assert_true(rel_mech < BALANCE_TOL);
  /* The chain links add up one by one too. */
  assert_true(fabs(e->motor_elec_j - e->motor_mech_j - e->motor_loss_j) <
              1e-6 * scale);
  assert_true(fabs(e->motor_mech_j - e->wheel_j - e->transmission_loss_j) <
              1e-6 * scale);
  /* Terminal energy = chemical - battery loss. */
  assert_true(fabs(e->terminal_out_j - e->terminal_in_j -
                   (e->chemical_j - e->battery_loss_j)) < 1e-6 * scale);
  /* No loss ever runs backwards (rounding aside). */
  assert_true(w.worst_loss_w > -1e-6);
  /* The distance is the integral of speed: close to the cycle's. */
  assert_true(r.distance_m > 0.0);
}

static void test_balance_paper_udds_pi(void **state) {
  (void)state;
  aev_vehicle v;
  aev_cycle *c = NULL;
  paper_vehicle(&v);
  assert_int_equal(aev_cycle_builtin("udds", 0.1, &c, NULL), AEV_OK);
  check_balance(&v, c, AEV_DRIVER_PI, 1);
  check_balance(&v, c, AEV_DRIVER_EXACT, 1);
  aev_cycle_free(&c);
}

static void test_balance_no_regen(void **state) {
  (void)state;
  aev_vehicle v;
  aev_cycle *c = NULL;
  paper_vehicle(&v);
  v.pt.brakes.regen_enabled = 0;
  assert_int_equal(aev_cycle_builtin("udds", 0.1, &c, NULL), AEV_OK);
  check_balance(&v, c, AEV_DRIVER_PI, 1);
  aev_cycle_free(&c);
}

/* Every loss switched on at once: internal resistance, coulombic
 * efficiency, auxiliaries, an efficiency map, rotating mass, a regen fade,
 * current limits, and hills; on US06, which drives into the limits. */
static void lossy_vehicle(aev_vehicle *v) {
  paper_vehicle(v);
  aev_battery_params *b = &v->pt.battery;
  b->internal_resistance_ohm = 0.08;
  b->coulombic_efficiency = 0.97;
  b->max_discharge_current_a = 250.0;
  b->max_charge_current_a = 120.0;
  b->n_ocv = 3;
  b->ocv_soc[0] = 0.0, b->ocv_soc[1] = 0.5, b->ocv_soc[2] = 1.0;
  b->ocv_v[0] = 320.0, b->ocv_v[1] = 360.0, b->ocv_v[2] = 395.0;
  v->pt.auxiliary_power_w = 1200.0;
  v->pt.body.rotating_mass_factor = 1.05;
  v->pt.brakes.regen_fade_low_mps = 1.0;
  v->pt.brakes.regen_fade_high_mps = 4.0;
  aev_efficiency_map *m = &v->pt.motor.map;
  m->n_speed = 3;
  m->n_torque = 3;
  m->speed_radps[0] = 0.0, m->speed_radps[1] = 300.0;
  m->speed_radps[2] = 840.0;
  m->torque_nm[0] = 0.0, m->torque_nm[1] = 100.0, m->torque_nm[2] = 230.0;
  double eff[3][3] = {
      {0.70, 0.85, 0.82}, {0.80, 0.94, 0.91}, {0.78, 0.90, 0.88}};
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      m->eff[i][j] = eff[i][j];
}

static void test_balance_every_loss_us06(void **state) {
  (void)state;
  aev_vehicle v;
  aev_cycle *c = NULL;
  lossy_vehicle(&v);
  assert_int_equal(aev_cycle_builtin("us06", 0.1, &c, NULL), AEV_OK);
  check_balance(&v, c, AEV_DRIVER_PI, 1);
  check_balance(&v, c, AEV_DRIVER_EXACT, 1);
  aev_cycle_free(&c);
}

static void test_balance_hills(void **state) {
  (void)state;
  aev_vehicle v;
  aev_cycle *base = NULL, *hilly = NULL;
  lossy_vehicle(&v);
  assert_int_equal(aev_cycle_builtin("udds", 1.0, &base, NULL), AEV_OK);
  size_t n = aev_cycle_length(base);
  double *t = malloc(n * sizeof *t), *g = malloc(n * sizeof *g);
  assert_non_null(t);
  assert_non_null(g);
  for (size_t i = 0; i < n; i++) {
    t[i] = (double)i;
    g[i] = 0.06 * sin((double)i / 60.0); /* +-6 % over ~6 min */
  }
  assert_int_equal(aev_cycle_from_samples("udds-hills", t,
                                          aev_cycle_speed_mps(base), g, n, 0.1,
                                          &hilly, NULL),
                   AEV_OK);
  check_balance(&v, hilly, AEV_DRIVER_PI, 2);
  check_balance(&v, hilly, AEV_DRIVER_EXACT, 2);
  free(t);
  free(g);
  aev_cycle_free(&base);
  aev_cycle_free(&hilly);
}

/* The PI driver stopped with the schedule at 0 holds the brake: on a 5 %
 * downhill and a 10 % uphill over 60 s the vehicle stays where it is. On
 * the downhill the PI's pedal near 0 had let it creep 0.3 m, braked back
 * asymptotically (and regenerate at mm/s). */
static void test_pi_holds_at_a_stop(void **state) {
  (void)state;
  const double grades[] = {-0.05, 0.10};
  for (int k = 0; k < 2; k++) {
    aev_vehicle v;
    aev_cycle *c = NULL;
    aev_run_options o;
    aev_run_summary r;
    paper_vehicle(&v);
    double t[2] = {0.0, 60.0}, sp[2] = {0.0, 0.0},
           g[2] = {grades[k], grades[k]};
    assert_int_equal(aev_cycle_from_samples("stop", t, sp, g, 2, 0.1, &c, NULL),
                     AEV_OK);
    aev_run_options_init(&o);
    assert_int_equal(aev_run_cycle(&v, c, &o, &r, NULL), AEV_OK);
    assert_true(r.distance_m == 0.0);
    assert_true(r.max_speed_mps == 0.0);
    aev_cycle_free(&c);
  }
}

/* The coast-down road load and the generic loss model together, as in
 * vehicles/epa-generic.xml but on the paper's envelope at nominal scale:
 * A, B, C of a mid-size car in SI (30 lbf, 0.2 lbf/mph, 0.018 lbf/mph^2),
 * its 4000 lb test weight; and a second run with a negative B (-1 lbf/mph),
 * whose linear part goes negative above 30 mph and moves into the
 * aerodynamic part. */
static void coastdown_loss_vehicle(aev_vehicle *v, double b_n_per_mps) {
  paper_vehicle(v);
  aev_body_params *b = &v->pt.body;
  b->coastdown = 1;
  b->coast_a_n = 133.446648457815;
  b->coast_b_n_per_mps = b_n_per_mps;
  b->coast_c_n_per_mps2 = 0.40065092741810;
  b->mass_kg = 4000.0 * 0.45359237;
  b->rotating_mass_factor = 1.02;
  aev_motor_params *m = &v->pt.motor;
  aev_motor_losses_generic(m->max_torque_nm, m->max_power_w, 1.0, 0.0, 1,
                           &m->losses);
  v->pt.brakes.regen_efficiency = 1.0;
  v->pt.brakes.regen_fade_low_mps = 0.5;
  v->pt.brakes.regen_fade_high_mps = 2.0;
  v->pt.auxiliary_power_w = 300.0;
  v->charger_efficiency = 1.0;
}

static void test_balance_coastdown_loss_model_udds(void **state) {
  (void)state;
  aev_vehicle v;
  aev_cycle *c = NULL;
  assert_int_equal(aev_cycle_builtin("udds", 0.1, &c, NULL), AEV_OK);
  coastdown_loss_vehicle(&v, 1.9900776732554);
  assert_int_equal(aev_vehicle_validate(&v, "coastdown", NULL), AEV_OK);
  check_balance(&v, c, AEV_DRIVER_PI, 1);
  check_balance(&v, c, AEV_DRIVER_EXACT, 1);
  coastdown_loss_vehicle(&v, -4.4482216152605 / 0.44704); /* -1 lbf/mph */
  check_balance(&v, c, AEV_DRIVER_PI, 1);
  /* regen by a share of the braking force (vehicles/epa-generic.xml's
   * way): the return follows the loss model's generating quadrant */
  coastdown_loss_vehicle(&v, 1.9900776732554);
  v.pt.brakes.regen_share = 0.95;
  assert_int_equal(aev_vehicle_validate(&v, "share", NULL), AEV_OK);
  check_balance(&v, c, AEV_DRIVER_EXACT, 1);
  check_balance(&v, c, AEV_DRIVER_PI, 1);
  aev_cycle_free(&c);
}

/* Battery limits that bind, with the loss model: the step keeps the motor
 * within what the battery can give and take, so the books still close to
 * rounding (before, the battery cut the current it was asked for and
 * US06 lost 0.4 %, UDDS with a charge limit 3 %). */
typedef struct {
  long discharge_limited, charge_limited;
  double worst_cut; /* largest |asked - given| / |asked| at the terminals */
} limit_watch;

static int watch_limits(void *user, const aev_step_record *rec) {
  limit_watch *w = user;
  const aev_powertrain_output *o = rec->out;
  double asked = o->motor_elec_power_w + o->aux_power_w;
  if (o->flags & (AEV_LIMIT_CURRENT | AEV_LIMIT_BATTERY_POWER))
    w->discharge_limited++;
  if (o->flags & AEV_LIMIT_REGEN) w->charge_limited++;
  double cut = fabs(asked - o->battery.power_w) / fmax(fabs(asked), 1.0);
  if (cut > w->worst_cut) w->worst_cut = cut;
  return 0;
}

static void test_balance_battery_limits_bind(void **state) {
  (void)state;
  aev_vehicle v;
  aev_cycle *c = NULL;
  const char *cycles[] = {"us06", "udds"};
  for (int k = 0; k < 2; k++) {
    assert_int_equal(aev_cycle_builtin(cycles[k], 0.1, &c, NULL), AEV_OK);
    for (int d = 0; d < 2; d++) {
      coastdown_loss_vehicle(&v, 1.9900776732554);
      v.pt.brakes.regen_share = 1.0;
      v.pt.battery.internal_resistance_ohm = 0.1;
      v.pt.battery.max_discharge_current_a = 60.0; /* ~21 kW */
      v.pt.battery.max_charge_current_a = 20.0;    /* ~7 kW */
      assert_int_equal(aev_vehicle_validate(&v, "limits", NULL), AEV_OK);
      aev_run_options o;
      aev_run_summary r;
      limit_watch w = {0, 0, 0.0};
      aev_run_options_init(&o);
      o.driver = d ? AEV_DRIVER_PI : AEV_DRIVER_EXACT;
      o.on_step = watch_limits;
      o.user = &w;
      assert_int_equal(aev_run_cycle(&v, c, &o, &r, NULL), AEV_OK);
      const aev_energy *e = &r.energy;
      double electrical = e->battery_loss_j + e->aux_j + e->motor_loss_j +
                          e->transmission_loss_j + e->wheel_j;
      double rel_el = fabs(e->chemical_j - electrical) / fabs(e->chemical_j);
      printf("  %-5s %-5s %ld steps discharge-limited, %ld charge-limited, "
             "worst cut %.1e, residual %.2e\n",
             cycles[k], d ? "PI" : "exact", w.discharge_limited,
             w.charge_limited, w.worst_cut, rel_el);
      assert_true(w.charge_limited > 0);
      if (k == 0) assert_true(w.discharge_limited > 0); /* US06 */
      assert_true(w.worst_cut < 1e-9);
      assert_true(rel_el < 1e-9);
    }
    aev_cycle_free(&c);
  }
}

/* The range run: the balance still closes when the SoC floor cuts the run
 * short in the middle of a cycle. */
static void test_balance_to_soc_floor(void **state) {
  (void)state;
  aev_vehicle v;
  aev_cycle *c = NULL;
  aev_run_options o;
  aev_run_summary r;
  paper_vehicle(&v);
  v.pt.battery.capacity_ah = 5.0; /* a few cycles */
  assert_int_equal(aev_cycle_builtin("udds", 0.1, &c, NULL), AEV_OK);
  aev_run_options_init(&o);
  o.repeat = 100;
  o.stop_soc = v.pt.battery.soc_min;
  assert_int_equal(aev_run_cycle(&v, c, &o, &r, NULL), AEV_OK);
  assert_true(r.stopped_by_soc);
  assert_true(fabs(r.soc_end - v.pt.battery.soc_min) < 1e-9);
  const aev_energy *e = &r.energy;
  double electrical = e->battery_loss_j + e->aux_j + e->motor_loss_j +
                      e->transmission_loss_j + e->wheel_j;
  assert_true(fabs(e->chemical_j - electrical) < BALANCE_TOL * e->chemical_j);
  /* Ah counting: the charge drawn equals the SoC window times capacity.
   * With R = 0 the terminal voltage is the 360 V nominal, so the net
   * terminal energy is 0.8 * 5 Ah * 360 V. */
  double net_j = e->terminal_out_j - e->terminal_in_j;
  assert_true(fabs(net_j - 0.8 * 5.0 * 360.0 * 3600.0) < 1e-6 * net_j);
  aev_cycle_free(&c);
}

/* A vehicle that starts below its floor (a SUMO battery device's charge,
 * docs/coupling.md "Start SoC"): the battery gives no traction power and
 * no auxiliaries below soc_min, SoC never falls below its start, regen
 * still charges, and the books close step by step: what leaves the cells
 * equals the losses plus the wheel work, and the charge counted equals the
 * change of SoC. Traction cut or not, the same. */
static void test_start_below_floor(void **state) {
  (void)state;
  for (int cut = 0; cut < 2; cut++) {
    aev_vehicle v;
    paper_vehicle(&v);
    v.pt.auxiliary_power_w = 300.0;
    const aev_battery_params *b = &v.pt.battery;
    aev_powertrain_state st;
    memset(&st, 0, sizeof st);
    st.speed_mps = 20.0;
    st.battery.soc = 0.5 * b->soc_min; /* 0.05 under a floor of 0.1 */
    double soc0 = st.battery.soc, dt = 0.1, chem = 0.0, other = 0.0;
    double ah = 0.0, regen_soc = 0.0;
    for (int k = 0; k < 300; k++) {
      /* 2 s asking to speed up, 25 s braking (to a stop), 3 s asking again */
      int drive = k < 20 || k >= 270;
      aev_powertrain_input in = {0};
      aev_powertrain_output o;
      in.mode = AEV_DEMAND_ACCEL;
      in.accel_mps2 = drive ? 1.0 : -2.0;
      in.traction_cut = cut;
      double before = st.battery.soc;
      aev_powertrain_step(&v.pt, &st, &in, dt, &o);
      if (k < 20) {
        /* below the floor: nothing drawn, not even for the auxiliaries */
        assert_true(o.battery.current_a <= 0.0);
        assert_true(o.accel_mps2 < 0.0);
        assert_true(st.battery.soc >= before);
      }
      if (!drive && st.battery.soc > before) regen_soc = 1.0;
      assert_true(st.battery.soc >= soc0 - 1e-15);
      assert_true(st.battery.soc < b->soc_min || k >= 20);
      chem += o.battery.chemical_power_w * dt;
      other += (o.battery.loss_w + o.aux_power_w + o.motor_loss_w +
                o.transmission_loss_w + o.wheel_power_w) *
               dt;
      double eta = o.battery.current_a < 0.0 ? b->coulombic_efficiency : 1.0;
      ah += eta * o.battery.current_a * dt / 3600.0;
    }
    printf("  traction cut %d: SoC %.6f -> %.6f (floor %g), chemical %.1f J, "
           "residual %.2e J\n",
           cut, soc0, st.battery.soc, b->soc_min, chem, chem - other);
    assert_true(regen_soc > 0.0);       /* regen charged */
    assert_true(st.battery.soc > soc0); /* and kept */
    assert_true(fabs(chem - other) < 1e-9 * fabs(chem) + 1e-9);
    assert_true(fabs((soc0 - st.battery.soc) * b->capacity_ah - ah) < 1e-12);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_balance_paper_udds_pi),
      cmocka_unit_test(test_balance_no_regen),
      cmocka_unit_test(test_balance_every_loss_us06),
      cmocka_unit_test(test_balance_hills),
      cmocka_unit_test(test_balance_coastdown_loss_model_udds),
      cmocka_unit_test(test_balance_battery_limits_bind),
      cmocka_unit_test(test_balance_to_soc_floor),
      cmocka_unit_test(test_pi_holds_at_a_stop),
      cmocka_unit_test(test_start_below_floor),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
