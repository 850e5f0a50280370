/* trace_csv.c - one CSV row per step of a drive-cycle run. A row is built in
 * a buffer and written with one call. The file is written as PATH.tmp and
 * renamed to PATH at close, so PATH is never half-written: a run that
 * stopped on an error still gets its trace up to the last finished step,
 * a failed write removes it, and a process killed mid-run leaves only the
 * .tmp. */
#define _POSIX_C_SOURCE 200809L /* stat */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "aev/trace.h"
#include "io/fsutil.h"
#include "strutil.h"

struct aev_trace {
  FILE *fp;
  int owns_fp;
  int failed;
  int time_digits;    /* decimals of time_s */
  char path[4096];    /* for messages: PATH_MAX */
  aev__out_file file; /* when owns_fp */
};

static const char header[] =
    "time_s,target_speed_mps,speed_mps,accel_mps2,pedal,grade,"
    "motor_torque_nm,motor_speed_radps,motor_mech_power_w,"
    "motor_elec_power_w,motor_current_a,battery_current_a,battery_voltage_v,"
    "battery_power_w,soc,regen_power_w,friction_force_n,wheel_force_n,"
    "distance_m,limits\n";

aev_status aev_trace_open(const char *path, aev_trace **out, aev_error *err) {
  aev_trace *t = calloc(1, sizeof *t);
  *out = NULL;
  if (!t) return aev_error_set(err, AEV_ERR_NOMEM, "%s: out of memory", path);
  snprintf(t->path, sizeof t->path, "%s", path);
  if (strcmp(path, "-") == 0) {
    t->fp = stdout;
  } else {
    /* A folder would only fail at the rename, after the whole run. (A
     * device or a pipe is written in place by aev__out_open.) */
    struct stat sb;
    if (stat(path, &sb) == 0 && S_ISDIR(sb.st_mode)) {
      free(t);
      return aev_error_set(err, AEV_ERR_IO, "%s: cannot write trace: %s", path,
                           strerror(EISDIR));
    }
    aev_status st = aev__out_open(&t->file, path, "trace", err);
    if (st != AEV_OK) {
      /* Named as the user gave it, not as PATH.tmp. */
      int e = errno;
      free(t);
      return st == AEV_ERR_IO
                 ? aev_error_set(err, st, "%s: cannot write trace: %s", path,
                                 strerror(e))
                 : st;
    }
    t->fp = t->file.fp;
    t->owns_fp = 1;
  }
  if (fputs(header, t->fp) < 0) t->failed = 1;
  t->time_digits = 3;
  *out = t;
  return AEV_OK;
}

void aev_trace_set_time_step(aev_trace *t, double dt_s) {
  if (!t || !(dt_s > 0.0) || !isfinite(dt_s)) return;
  /* The fewest decimals (3 to 9) that print dt exactly, else enough for a
   * hundredth of it. */
  int d = 3;
  while (d < 9 && fabs(dt_s * pow(10.0, d) - round(dt_s * pow(10.0, d))) >
                      1e-6 * dt_s * pow(10.0, d))
    d++;
  if (d == 9) d = (int)ceil(-log10(dt_s)) + 2;
  t->time_digits = d < 3 ? 3 : d > 9 ? 9 : d;
}

aev_status aev_trace_write(aev_trace *t, const aev_step_record *rec,
                           aev_error *err) {
  const aev_powertrain_output *o = rec->out;
  char flags[160], row[768];
  aev_limit_format(o->flags, flags, sizeof flags);
  int n = snprintf(
      row, sizeof row,
      "%.*f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.1f,%.1f,%.3f,%.3f,%.3f,%.1f,"
      "%.7f,%.1f,%.2f,%.2f,%.3f,%s\n",
      t->time_digits, rec->time_s, aev__shown(rec->target_speed_mps, 4),
      aev__shown(o->speed_mps, 4), aev__shown(o->accel_mps2, 4),
      aev__shown(rec->pedal, 4), aev__shown(rec->grade, 4),
      aev__shown(o->motor_torque_nm, 3), aev__shown(o->motor_speed_radps, 3),
      aev__shown(o->motor_mech_power_w, 1),
      aev__shown(o->motor_elec_power_w, 1), aev__shown(o->motor_current_a, 3),
      aev__shown(o->battery.current_a, 3), aev__shown(o->battery.voltage_v, 3),
      aev__shown(o->battery.power_w, 1), rec->state->battery.soc,
      aev__shown(o->regen_power_w, 1), aev__shown(o->friction_force_n, 2),
      aev__shown(o->wheel_force_n, 2), rec->state->distance_m, flags);
  if (t->failed || n < 0 || fwrite(row, 1, (size_t)n, t->fp) != (size_t)n) {
    t->failed = 1;
    return aev_error_set(err, AEV_ERR_IO, "%s: write failed: %s", t->path,
                         strerror(errno));
  }
  return AEV_OK;
}

int aev_trace_step_fn(void *user, const aev_step_record *rec) {
  return aev_trace_write((aev_trace *)user, rec, NULL) != AEV_OK;
}

aev_status aev_trace_close(aev_trace **tp, aev_error *err) {
  aev_trace *t = tp ? *tp : NULL;
  aev_status st = AEV_OK;
  if (!t) return AEV_OK;
  if (fflush(t->fp) != 0) t->failed = 1;
  if (t->owns_fp)
    st = aev__out_close(&t->file, t->failed, err);
  else if (t->failed)
    st =
        aev_error_set(err, AEV_ERR_IO, "%s: writing the trace failed", t->path);
  free(t);
  *tp = NULL;
  return st;
}
