/* bench_step.c - steps per second of the pure powertrain step on one core.
 *
 * Drives the paper vehicle over UDDS at 0.1 s, over and over, in the three
 * ways the library uses the step: imposed acceleration (the SUMO coupling's
 * mode), pedal from the PI driver, and the whole cycle runner with its
 * bookkeeping. Prints one line per mode with steps/s, and the ratio to the
 * 20 M steps/s target. Usage: bench_step VEHICLE.xml [SECONDS_PER_MODE]
 * or bench_step VEHICLE.xml --passes N: a fixed amount of work (N passes of
 * the imposed-acceleration mode), for instruction counts under callgrind. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "aev/sim.h"

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef enum { MODE_ACCEL, MODE_PEDAL } step_mode;

/* One pass over the cycle; returns a checksum so nothing is optimised out. */
static double pass(const aev_vehicle *v, const double *speed, size_t n,
                   double dt, step_mode mode) {
  aev_powertrain_state s = {0};
  aev_driver_state ds = {0};
  aev_powertrain_output out;
  aev_powertrain_input in = {0};
  s.battery.soc = v->pt.battery.soc_initial;
  in.mode = mode == MODE_ACCEL ? AEV_DEMAND_ACCEL : AEV_DEMAND_PEDAL;
  for (size_t k = 0; k + 1 < n; k++) {
    if (mode == MODE_ACCEL)
      in.accel_mps2 = (speed[k + 1] - s.speed_mps) / dt;
    else
      in.pedal = aev_driver_step(&v->driver, &ds, speed[k + 1], s.speed_mps,
                                 0.0, dt, NULL);
    aev_powertrain_step(&v->pt, &s, &in, dt, &out);
  }
  return s.battery.soc + s.distance_m;
}

int main(int argc, char **argv) {
  aev_vehicle v;
  aev_error err;
  aev_cycle *c = NULL;
  int fixed = argc > 3 && strcmp(argv[2], "--passes") == 0;
  double budget_s = argc > 2 && !fixed ? atof(argv[2]) : 2.0;
  if (argc < 2) {
    fprintf(stderr, "usage: bench_step VEHICLE.xml [SECONDS_PER_MODE]\n");
    return 2;
  }
  if (aev_vehicle_load(argv[1], &v, &err) != AEV_OK ||
      aev_cycle_builtin("udds", 0.1, &c, &err) != AEV_OK) {
    fprintf(stderr, "bench_step: %s\n", err.message);
    return 3;
  }
  const double *speed = aev_cycle_speed_mps(c);
  size_t n = aev_cycle_length(c);
  const char *names[] = {"step, imposed accel (SUMO mode)",
                         "step + PI driver (cycle mode)",
                         "aev_run_cycle (with bookkeeping)"};
  double check = 0.0;
  if (fixed) {
    long passes = atol(argv[3]);
    for (long i = 0; i < passes; i++)
      check += pass(&v, speed, n, 0.1, MODE_ACCEL);
    printf("%ld steps\n", passes * (long)(n - 1));
    fprintf(stderr, "checksum %g\n", check);
    aev_cycle_free(&c);
    return 0;
  }
  for (int mode = 0; mode < 3; mode++) {
    long steps = 0;
    double t0 = now_s(), t = t0;
    while (t - t0 < budget_s) {
      if (mode < 2) {
        check += pass(&v, speed, n, 0.1, (step_mode)mode);
      } else {
        aev_run_options o;
        aev_run_summary r;
        aev_run_options_init(&o);
        aev_run_cycle(&v, c, &o, &r, NULL);
        check += r.distance_m;
      }
      steps += (long)(n - 1);
      t = now_s();
    }
    double rate = (double)steps / (t - t0);
    printf("%-36s %8.2f M steps/s  (%.2fx the 20 M target)\n", names[mode],
           rate / 1e6, rate / 20e6);
  }
  fprintf(stderr, "checksum %g\n", check);
  aev_cycle_free(&c);
  return 0;
}
