/* fuzz/fuzz_epa_csv.c - libFuzzer target: EPA BEV results CSV files, and
 * the data-error check run on every loaded row.
 *
 * A loaded row must keep every promise of aev/epa.h: terminated strings,
 * increasing line numbers, finite numbers of the right signs (a result may
 * be NAN: an empty cell), a road load that stays positive up to 100 mph.
 * aev_epa_check then runs on it without and with the wheel energies of the
 * car's road load on UDDS and HWFET (computed here as aevsim validate
 * does), and must give 0 or AEV_EPA_* bits with a terminated reason, or -1
 * exactly when those energies are unusable (an absurd road load overflows
 * them). */
#include "fuzz_util.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "aev/cycle.h"
#include "aev/epa.h"

#define FLAGS_ALL                                                              \
  (AEV_EPA_UDDS_MPGE | AEV_EPA_UDDS_WH | AEV_EPA_HWFET_MPGE |                  \
   AEV_EPA_HWFET_WH | AEV_EPA_RATED_HP)

static aev_cycle *builtin(const char *name) {
  aev_cycle *c = NULL;
  aev_error err;
  aev_status st = aev_cycle_builtin(name, 1.0, &c, &err);
  FUZZ_CHECK(st == AEV_OK, "%s", err.message);
  return c;
}

static int energy_ok(const aev_cycle_wheel_energy *e) {
  return isfinite(e->pos_wh_per_mi) && e->pos_wh_per_mi > 0.0 &&
         isfinite(e->neg_wh_per_mi) && e->neg_wh_per_mi >= 0.0;
}

static void check_text(const char *s, size_t size, const char *what) {
  FUZZ_CHECK(memchr(s, '\0', size) != NULL, "%s is not terminated", what);
}

static void check_result(double x, const char *what) {
  FUZZ_CHECK(isnan(x) || (isfinite(x) && x > 0.0), "%s = %g", what, x);
}

static void check_row(const aev_epa_row *r, int prev_line) {
  check_text(r->make, sizeof r->make, "make");
  check_text(r->model, sizeof r->model, "model");
  check_text(r->test_id, sizeof r->test_id, "test_id");
  check_text(r->drive, sizeof r->drive, "drive");
  FUZZ_CHECK(r->line > prev_line, "line %d after %d", r->line, prev_line);
  FUZZ_CHECK(r->config >= 0, "config %d", r->config);
  FUZZ_CHECK(isfinite(r->rated_hp) && r->rated_hp > 0.0, "rated_hp %g",
             r->rated_hp);
  FUZZ_CHECK(isfinite(r->etw_lb) && r->etw_lb > 0.0, "etw %g", r->etw_lb);
  FUZZ_CHECK(isfinite(r->a_lbf) && r->a_lbf >= 0.0, "A %g", r->a_lbf);
  FUZZ_CHECK(isfinite(r->b_lbf_per_mph), "B %g", r->b_lbf_per_mph);
  FUZZ_CHECK(isfinite(r->c_lbf_per_mph2) && r->c_lbf_per_mph2 >= 0.0, "C %g",
             r->c_lbf_per_mph2);
  check_result(r->udds_mpge, "udds_mpge");
  check_result(r->hwfet_mpge, "hwfet_mpge");
  check_result(r->udds_wh_per_mi, "udds_wh_per_mi");
  check_result(r->hwfet_wh_per_mi, "hwfet_wh_per_mi");
  /* F(v) > 0 on (0, 100] mph, up to rounding: the loader tests the ends and
   * the minimum exactly, this samples the range. */
  for (int i = 1; i <= 200; i++) {
    const double v = 0.5 * i;
    const double f =
        r->a_lbf + r->b_lbf_per_mph * v + r->c_lbf_per_mph2 * v * v;
    const double scale =
        r->a_lbf + fabs(r->b_lbf_per_mph) * v + r->c_lbf_per_mph2 * v * v;
    FUZZ_CHECK(f > -1e-9 * scale, "road load %g + %g v + %g v^2 = %g at %g mph",
               r->a_lbf, r->b_lbf_per_mph, r->c_lbf_per_mph2, f, v);
  }
}

static void check_flags(const aev_epa_row *r, const aev_cycle_wheel_energy *u,
                        const aev_cycle_wheel_energy *h) {
  char reason[2048], small[16];
  const int usable = (u == NULL || energy_ok(u)) && (h == NULL || energy_ok(h));
  memset(reason, 'X', sizeof reason);
  const int flags = aev_epa_check(r, u, h, reason, sizeof reason);
  check_text(reason, sizeof reason, "reason");
  if (!usable) {
    FUZZ_CHECK(flags == -1, "unusable wheel energy, flags %d", flags);
    return;
  }
  FUZZ_CHECK(flags >= 0 && (flags & ~FLAGS_ALL) == 0, "flags %d (line %d)",
             flags, r->line);
  FUZZ_CHECK((flags == 0) == (reason[0] == '\0'), "flags %d, reason '%s'",
             flags, reason);
  /* A short buffer gets the same verdict and a cut, terminated reason. */
  memset(small, 'X', sizeof small);
  FUZZ_CHECK(aev_epa_check(r, u, h, small, sizeof small) == flags,
             "another verdict with a short buffer");
  check_text(small, sizeof small, "short reason");
  FUZZ_CHECK(strncmp(small, reason, sizeof small - 1) == 0,
             "short reason '%s' is not the start of '%s'", small, reason);
  FUZZ_CHECK(aev_epa_check(r, u, h, NULL, 0) == flags,
             "another verdict without a buffer");
  /* The kWh/100 mi reading: the same verdict; a value only for a flagged
   * "MPGe" (10 x it, inside the car's band, so finite and > 0). */
  double likely[2] = {-1.0, -1.0};
  FUZZ_CHECK(aev_epa_check_reread(r, u, h, NULL, 0, likely) == flags,
             "another verdict from aev_epa_check_reread");
  const int bit[2] = {AEV_EPA_UDDS_MPGE, AEV_EPA_HWFET_MPGE};
  const double mpge[2] = {r->udds_mpge, r->hwfet_mpge};
  for (int k = 0; k < 2; k++)
    FUZZ_CHECK(
        isnan(likely[k]) || (isfinite(likely[k]) && likely[k] > 0.0 &&
                             (flags & bit[k]) && likely[k] == 10.0 * mpge[k]),
        "reread %d = %g with flags %d, MPGe %g", k, likely[k], flags, mpge[k]);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static aev_cycle *udds, *hwfet;
  if (udds == NULL) { /* kept for the whole process */
    udds = builtin("udds");
    hwfet = builtin("hwfet");
  }
  const char *path = fuzz_input_path(data, size);
  aev_epa_row *rows = (aev_epa_row *)&rows; /* must be reset */
  size_t n = (size_t)-1;
  aev_error err;
  fuzz_error_init(&err);
  aev_status st = aev_epa_load(path, &rows, &n, &err);
  fuzz_note(st, &err);
  if (st == AEV_OK) {
    FUZZ_CHECK(rows != NULL && n >= 1, "AEV_OK with %zu rows", n);
    for (size_t i = 0; i < n; i++) {
      const aev_epa_row *r = &rows[i];
      check_row(r, i > 0 ? rows[i - 1].line : 0);
      const aev_cycle_wheel_energy u = aev_epa_wheel_energy(r, udds);
      const aev_cycle_wheel_energy h = aev_epa_wheel_energy(r, hwfet);
      check_flags(r, NULL, NULL);
      check_flags(r, &u, NULL);
      check_flags(r, &u, &h);
    }
  } else {
    FUZZ_CHECK(rows == NULL && n == 0, "%s with rows %p, n %zu",
               aev_status_name(st), (void *)rows, n);
    fuzz_check_error(st, &err, path);
  }
  aev_epa_free(&rows);
  FUZZ_CHECK(rows == NULL, "aev_epa_free left the pointer");

  /* Keeping refused rows: it fails only where the strict load fails for the
   * file's structure; the rows it keeps whole are the strict load's checks,
   * and a refused row names its line. */
  size_t n_keep = (size_t)-1;
  aev_error kerr;
  fuzz_error_init(&kerr);
  aev_status kst = aev_epa_load_keep(path, &rows, &n_keep, &kerr);
  if (st == AEV_OK)
    FUZZ_CHECK(kst == AEV_OK && n_keep == n, "keep: %s, %zu rows against %zu",
               aev_status_name(kst), n_keep, n);
  if (kst == AEV_OK) {
    for (size_t i = 0; i < n_keep; i++) {
      const aev_epa_row *r = &rows[i];
      if (r->refused == AEV_OK) {
        check_row(r, i > 0 ? rows[i - 1].line : 0);
        continue;
      }
      char where[32];
      snprintf(where, sizeof where, ":%d: ", r->line);
      FUZZ_CHECK(strstr(r->refused_why, where) != NULL,
                 "refused row without its line: %s", r->refused_why);
    }
  } else {
    FUZZ_CHECK(st != AEV_OK, "keep failed (%s) where the strict load passed",
               aev_status_name(kst));
    fuzz_check_error(kst, &kerr, path);
  }
  aev_epa_free(&rows);
  return 0;
}
