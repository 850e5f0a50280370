/* model/epa_check.c - data errors in an EPA BEV results row (aev/epa.h).
 *
 * A row carries, per cycle, two figures that are one measurement: the AC
 * energy drawn from the wall per mile (Wh/mi) and MPGe = 33,705 / (Wh/mi).
 * The car's own road load and test weight say how much work the wheels must
 * do on the cycle: pos (driving) and neg (braking), per mile. A figure is
 * judged against that, never against other cars, so the bounds hold for a
 * car that is not in any file. The numbers below are physical limits with
 * margins, not fitted to a data set.
 *
 * a. Consistency. MPGe x Wh/mi = 33,705 Wh. Published figures are rounded to
 *    0.1 (0.3 % at the smallest genuine values, ~60 MPGe); a 2 % tolerance
 *    also covers the 33.7 kWh/gal round figure and a source that derived one
 *    figure from a more coarsely rounded other. When they disagree, the one
 *    that the car's physics (c) rules out is the wrong one; if c cannot tell,
 *    the other cycle (the ratio test below) may; else both are reported.
 *
 * b. kWh/100 mi in the MPGe column. (1) MPGe ~ Wh/mi / 10 within 10 % (the
 *    rounding of a kWh/100 mi figure to 0.1 and a source that took it from a
 *    different run), tested only when the product test (a) fails: a genuine
 *    580 Wh/mi car has MPGe = 58 ~ 580 / 10. (2) MPGe below 50, unless the
 *    car's physics (c) allows it as MPGe and rules out the kWh/100 mi
 *    reading (a heavy truck's 49 MPGe that cannot be 490 Wh/mi is kept;
 *    where both readings fit it is flagged as undecidable and not re-read;
 *    without wheel energies every one is flagged): energy use in kWh/100 mi
 *    lies between ~15 and ~45 for light-duty BEVs, while no BEV
 *    reaches 50 unadjusted MPGe from above: the least efficient one, the 2022
 *    GMC Hummer EV (9,000 lb), is rated 47 MPGe combined on the label (EPA
 *    filings), about 47 / 0.7 = 67 unadjusted; the least efficient labelled
 *    2022 car, the Audi e-tron S, 63 on the label (~90 unadjusted). Read as
 *    kWh/100 mi the figure is 10 x "MPGe" Wh/mi; the message says whether the
 *    car's physics (c) and the other cycle accept that reading.
 *
 * c. Physics of this car, per cycle.
 *    Floor: with a lossless drive and charger the wall must still supply pos
 *    minus what braking gives back. Braking energy goes wheel -> motor ->
 *    inverter -> battery and back out to the wheels; each way is at best
 *    ~0.9 (peak motor 0.96 x inverter 0.98 x gear 0.98 x battery 0.98), so at
 *    most 0.8 of neg returns. AC >= pos - 0.8 neg; the floor is 0.9 x that,
 *    for the uncertainty of target coefficients against the dynamometer's
 *    and of the 1 s trace.
 *    Ceiling: the least efficient plausible drive and no regeneration at all,
 *    plus accessories. Wall to wheel = charging (EVSE, on-board charger and
 *    battery charge losses, as SAE J1634 measures them) >= 0.83 x battery
 *    discharge >= 0.97 x inverter + motor over the cycle >= 0.82 on HWFET
 *    (highway load; induction machines 0.85-0.90, permanent-magnet
 *    0.90-0.94) and >= 0.72 on UDDS (light urban load) x reduction gear
 *    >= 0.96: 0.63 on HWFET, 0.55 on UDDS. Accessories: climate control is
 *    off on the dynamometer; 12 V loads, pumps and fans draw 0.2-0.5 kW;
 *    1 kW allowed, i.e. 51 Wh/mi at the UDDS mean speed (19.59 mph) and
 *    20.7 Wh/mi at the HWFET one (48.27 mph).
 *    Ratio: one drive serves both cycles. UDDS / HWFET AC is bounded by the
 *    extremes of ((pos_u - ru neg_u) / eta_u + acc_u) / ((pos_h - rh neg_h)
 *    / eta_h + acc_h) over regen returns ru, rh in [0, 0.8], accessories in
 *    [0, 1 kW], eta_h in [0.63, 1] and eta_u / eta_h in [0.75, 1.1]: urban
 *    light load costs the motor at most a quarter of its highway efficiency
 *    and cannot make it much better, while charger, battery and gear are the
 *    same parts.
 *
 *    Power: rated_hp is the drive's peak; the cycle's peak power at the
 *    wheels (road load plus ETW times acceleration, times speed) must be
 *    within it even with a lossless drive, or the car could not have
 *    driven the schedule: the rating is wrong (kW for hp, a lost digit).
 *    Only gross errors are caught: real drives have margin to spare (UDDS
 *    needs about 40 kW of a 4000 lb car, HWFET about 35 kW).
 *
 * d. Label-adjusted values (label MPGe = 0.7 x unadjusted, so Wh/mi x 1.43).
 *    They show as AC above the ceiling of c while 0.7 x AC is inside the
 *    band; the message names that cause. A value far above the ceiling even
 *    after x 0.7 is reported as a unit or typing error. If only one of the
 *    pair was adjusted, their product is 0.7 or 1/0.7 of 33,705 (a, 2 %).
 *    Limit: an adjusted row is only caught when the car's true wall-to-wheel
 *    efficiency is high enough that / 0.7 crosses the ceiling (HWFET: true AC
 *    below ~0.7 x (pos / 0.63 + 20.7)); a label-adjusted row of a car whose
 *    true efficiency is modest stays physically possible and is not flagged.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "aev/epa.h"

#define CONSISTENCY_TOL 0.02
#define KWH100_TOL 0.10
#define BEV_MPGE_MIN 50.0
#define LABEL_FACTOR 0.7
#define REGEN_RETURN_MAX 0.8
#define FLOOR_MARGIN 0.9
#define ETA_MIN_UDDS 0.55
#define ETA_MIN_HWFET 0.63
#define ACCESSORY_MAX_W 1000.0
#define UDDS_MEAN_MPH 19.59  /* 11.990 km in 1369 s */
#define HWFET_MEAN_MPH 48.27 /* 16.507 km in 765 s */
#define ETA_RATIO_MIN 0.75   /* eta_udds / eta_hwfet */
#define ETA_RATIO_MAX 1.1

typedef struct {
  const char *name; /* "UDDS" */
  double mpge, wh;  /* given, NAN if empty */
  int bit_mpge, bit_wh;
  const aev_cycle_wheel_energy *we; /* NULL: no physics checks */
  double lo, hi;                    /* the plausible AC band, Wh/mi */
  int flags;
  int label;        /* found label-adjusted */
  double trusted;   /* the AC Wh/mi that passed, else NAN */
  int low;          /* (b2) "MPGe" below any BEV's: the head says so */
  int low_both;     /* (b2) and both readings fit the car: undecidable */
  int brief;        /* the other cycle already explained b2's bound */
  double kwh_guess; /* 10 x "MPGe" when that fits the band, else NAN */
  double kwh_ratio; /* the UDDS/HWFET ratio that reading gives, if refused */
  double kwh_other; /* the other cycle's Wh/mi it was refused against */
  const char *kwh_other_name;
  double ambiguous_w, ambiguous_m; /* (a) undecided: the two candidates */
  char head[640]; /* (b2), finished once the other cycle has been seen */
  char msg[640];  /* everything else */
} cycle_eval;

static void say(char *buf, size_t size, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static void say(char *buf, size_t size, const char *fmt, ...) {
  const size_t used = strlen(buf);
  if (used + 1 >= size) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf + used, size - used, fmt, ap);
  va_end(ap);
}

static int in_band(const cycle_eval *c, double e) {
  return c->we != NULL && e >= c->lo && e <= c->hi;
}

/* The range of UDDS / HWFET AC energy that one drive allows (see c). */
static void ratio_range(const aev_cycle_wheel_energy *u,
                        const aev_cycle_wheel_energy *h, double *lo,
                        double *hi) {
  const double acc_u = ACCESSORY_MAX_W / UDDS_MEAN_MPH;
  const double acc_h = ACCESSORY_MAX_W / HWFET_MEAN_MPH;
  *lo = INFINITY;
  *hi = -INFINITY;
  /* Linear-fractional in each variable: the extremes are at the corners. */
  for (int corner = 0; corner < 32; corner++) {
    const double ru = (corner & 1) ? REGEN_RETURN_MAX : 0.0;
    const double rh = (corner & 2) ? REGEN_RETURN_MAX : 0.0;
    const double q = (corner & 4) ? ETA_RATIO_MAX : ETA_RATIO_MIN;
    const double eta_h = (corner & 8) ? 1.0 : ETA_MIN_HWFET;
    const double p = (corner & 16) ? 1.0 : 0.0;
    const double num =
        (u->pos_wh_per_mi - ru * u->neg_wh_per_mi) / (q * eta_h) + p * acc_u;
    const double den =
        (h->pos_wh_per_mi - rh * h->neg_wh_per_mi) / eta_h + p * acc_h;
    if (!(den > 0.0)) continue;
    *lo = fmin(*lo, num / den);
    *hi = fmax(*hi, num / den);
  }
}

/* Judges an AC energy e (Wh/mi, from the figures in bits) against the band. */
static void check_energy(cycle_eval *c, double e, int bits) {
  if (c->we == NULL) {
    c->trusted = e;
    return;
  }
  if (e < c->lo) {
    c->flags |= bits;
    say(c->msg, sizeof c->msg,
        " %s: %.1f Wh/mi is below the %.0f Wh/mi that this car's road load "
        "and mass need on the cycle even with a lossless drive and the best "
        "possible regeneration: impossible; check the figure and the "
        "road-load coefficients.",
        c->name, e, c->lo);
  } else if (e > c->hi) {
    c->flags |= bits;
    const double unadj = LABEL_FACTOR * e;
    if (in_band(c, unadj)) {
      c->label = 1;
      say(c->msg, sizeof c->msg,
          " %s: %.1f Wh/mi (%.1f MPGe) is above the %.0f Wh/mi that even the "
          "least efficient plausible drive needs for this car's road load, "
          "while 0.7 x it, %.1f Wh/mi (%.1f MPGe), fits: it looks "
          "label-adjusted (label MPGe = 0.7 x unadjusted); use the "
          "unadjusted dynamometer figures.",
          c->name, e, AEV_EPA_WH_PER_GALLON / e, c->hi, unadj,
          AEV_EPA_WH_PER_GALLON / unadj);
    } else {
      say(c->msg, sizeof c->msg,
          " %s: %.1f Wh/mi (%.1f MPGe) is %.1f times the %.0f Wh/mi that "
          "even the least efficient plausible drive needs for this car's road "
          "load, and too high to be a label-adjusted value: a unit or typing "
          "error; check the source.",
          c->name, e, AEV_EPA_WH_PER_GALLON / e, e / c->hi, c->hi);
    }
  } else {
    c->trusted = e;
  }
}

/* (b2) "MPGe" below any BEV's. consistent: the Wh/mi is 33,705 / it. The
 * verdict on the kWh/100 mi reading waits for the other cycle (low_finish). */
static void low_mpge(cycle_eval *c, int consistent) {
  c->flags |= c->bit_mpge | (consistent ? c->bit_wh : 0);
  c->low = 1;
  say(c->head, sizeof c->head,
      " %s: %.1f \"MPGe\" is below %.0f, which no BEV is known to be", c->name,
      c->mpge, BEV_MPGE_MIN);
  if (!c->brief)
    say(c->head, sizeof c->head,
        " (the least efficient, the GMC Hummer EV, has ~67 unadjusted MPGe)");
  const double as_mpge = AEV_EPA_WH_PER_GALLON / c->mpge;
  c->low_both = in_band(c, as_mpge); /* the kWh reading fits too */
  if (c->low_both)
    say(c->head, sizeof c->head,
        "; as MPGe it would mean %.0f Wh/mi, which this car's road load "
        "allows (%.0f-%.0f Wh/mi)",
        as_mpge, c->lo, c->hi);
  else if (c->we != NULL)
    say(c->head, sizeof c->head,
        " and this car cannot be: it would mean %.0f Wh/mi, outside the "
        "%.0f-%.0f Wh/mi its road load allows",
        as_mpge, c->lo, c->hi);
  if (consistent)
    say(c->head, sizeof c->head, ", and its %.1f Wh/mi is just 33,705 / %.1f",
        c->wh, c->mpge);
  const double guess = 10.0 * c->mpge;
  if (in_band(c, guess)) c->kwh_guess = guess;
}

static void low_finish(cycle_eval *c, double lo, double hi) {
  if (!c->low) return;
  const double guess = 10.0 * c->mpge;
  if (c->low_both && isfinite(c->kwh_ratio)) {
    say(c->head, sizeof c->head,
        "; read as kWh/100 mi it would be %.0f Wh/mi, which the %s figure "
        "(%.1f Wh/mi) rules out (the UDDS/HWFET ratio would be %.2f, "
        "outside the %.2f-%.2f this car allows): the MPGe reading is the "
        "likelier, but below any known BEV's: check the source.",
        guess, c->kwh_other_name, c->kwh_other, c->kwh_ratio, lo, hi);
  } else if (c->low_both) {
    say(c->head, sizeof c->head,
        "; read as kWh/100 mi it would be %.0f Wh/mi, which fits as well: "
        "the two readings cannot be told apart; check the source.",
        guess);
  } else if (c->we == NULL) {
    say(c->head, sizeof c->head,
        "; it looks like kWh/100 mi (%.0f Wh/mi, %.1f MPGe).", guess,
        AEV_EPA_WH_PER_GALLON / guess);
  } else if (!isfinite(c->kwh_guess)) {
    say(c->head, sizeof c->head,
        "; read as kWh/100 mi it would be %.0f Wh/mi, outside the "
        "%.0f-%.0f Wh/mi this car's road load allows, so it is not that "
        "either: check the source.",
        guess, c->lo, c->hi);
  } else if (isfinite(c->kwh_ratio)) {
    say(c->head, sizeof c->head,
        "; read as kWh/100 mi it would be %.0f Wh/mi, which fits this cycle "
        "alone (%.0f-%.0f Wh/mi) but not the %s figure (%.1f Wh/mi): the "
        "UDDS/HWFET ratio would be %.2f, outside the %.2f-%.2f this car "
        "allows; more likely a typing error (e.g. a lost digit): check the "
        "source.",
        guess, c->lo, c->hi, c->kwh_other_name, c->kwh_other, c->kwh_ratio, lo,
        hi);
  } else {
    say(c->head, sizeof c->head,
        "; read as kWh/100 mi it is %.0f Wh/mi (%.1f MPGe), which fits this "
        "car's road load (%.0f-%.0f Wh/mi): it looks like kWh/100 mi; "
        "re-derive MPGe and Wh/mi from it.",
        guess, AEV_EPA_WH_PER_GALLON / guess, c->lo, c->hi);
  }
}

/* (b2) applies to an "MPGe" below any BEV's unless this car's physics
 * allows it as MPGe and rules it out as kWh/100 mi: a heavy truck's 49
 * MPGe (688 Wh/mi) that cannot be 490 Wh/mi is kept; one that could be
 * either is flagged as undecidable, and not re-read. */
static int low_and_undecided(const cycle_eval *c) {
  return c->mpge < BEV_MPGE_MIN &&
         (!in_band(c, AEV_EPA_WH_PER_GALLON / c->mpge) ||
          in_band(c, 10.0 * c->mpge));
}

static int near(double x, double want, double tol) {
  return fabs(x - want) <= tol * want;
}

/* Pass 1: one cycle on its own. */
static void eval_cycle(cycle_eval *c) {
  const int has_m = isfinite(c->mpge), has_w = isfinite(c->wh);
  const double wm = has_m ? AEV_EPA_WH_PER_GALLON / c->mpge : NAN;
  if (!has_m && !has_w) return;
  if (!has_w) {
    if (low_and_undecided(c))
      low_mpge(c, 0);
    else
      check_energy(c, wm, c->bit_mpge);
    return;
  }
  if (!has_m) {
    check_energy(c, c->wh, c->bit_wh);
    return;
  }
  const double prod = c->mpge * c->wh / AEV_EPA_WH_PER_GALLON;
  const int consistent = near(prod, 1.0, CONSISTENCY_TOL);
  const int kwh = near(c->mpge, c->wh / 10.0, KWH100_TOL);
  const int mpge_adj = near(prod, LABEL_FACTOR, CONSISTENCY_TOL);
  const int wh_adj = near(prod, 1.0 / LABEL_FACTOR, CONSISTENCY_TOL);
  if (consistent) {
    if (low_and_undecided(c))
      low_mpge(c, 1);
    else
      check_energy(c, c->wh, c->bit_mpge | c->bit_wh);
  } else if (kwh) {
    c->flags |= c->bit_mpge;
    say(c->msg, sizeof c->msg,
        " %s: \"MPGe\" %.1f is the Wh/mi %.1f / 10: the MPGe column holds "
        "kWh/100 mi; the MPGe is 33,705 / %.1f = %.1f.",
        c->name, c->mpge, c->wh, c->wh, AEV_EPA_WH_PER_GALLON / c->wh);
    check_energy(c, c->wh, c->bit_wh);
  } else if (low_and_undecided(c)) {
    low_mpge(c, 0);
    check_energy(c, c->wh, c->bit_wh);
  } else if (mpge_adj) {
    c->flags |= c->bit_mpge;
    say(c->msg, sizeof c->msg,
        " %s: MPGe %.1f is 0.7 x 33,705 / %.1f Wh/mi: the MPGe looks "
        "label-adjusted and the Wh/mi does not; the unadjusted MPGe is "
        "%.1f.",
        c->name, c->mpge, c->wh, AEV_EPA_WH_PER_GALLON / c->wh);
    check_energy(c, c->wh, c->bit_wh);
  } else if (wh_adj) {
    c->flags |= c->bit_wh;
    say(c->msg, sizeof c->msg,
        " %s: %.1f Wh/mi is 33,705 / %.1f MPGe / 0.7: the Wh/mi looks "
        "label-adjusted and the MPGe does not; the unadjusted Wh/mi is "
        "%.1f.",
        c->name, c->wh, c->mpge, wm);
    check_energy(c, wm, c->bit_mpge);
  } else {
    say(c->msg, sizeof c->msg,
        " %s: MPGe %.1f x %.1f Wh/mi = %.0f, not 33,705 (+-2 %%)", c->name,
        c->mpge, c->wh, prod * AEV_EPA_WH_PER_GALLON);
    const int w_ok = in_band(c, c->wh), m_ok = in_band(c, wm);
    if (w_ok && !m_ok) {
      c->flags |= c->bit_mpge;
      c->trusted = c->wh;
      say(c->msg, sizeof c->msg,
          ": the MPGe is wrong, as it means %.1f Wh/mi, outside the "
          "%.0f-%.0f Wh/mi this car's road load allows, while the Wh/mi "
          "fits.",
          wm, c->lo, c->hi);
    } else if (m_ok && !w_ok) {
      c->flags |= c->bit_wh;
      c->trusted = wm;
      say(c->msg, sizeof c->msg,
          ": the Wh/mi is wrong, as it is outside the %.0f-%.0f Wh/mi this "
          "car's road load allows, while the MPGe's %.1f Wh/mi fits.",
          c->lo, c->hi, wm);
    } else {
      c->flags |= c->bit_mpge | c->bit_wh;
      if (c->we != NULL) {
        /* Only when each fits can the other cycle tell them apart; when
         * neither does, both stay wrong whatever the ratio says. */
        if (w_ok) {
          c->ambiguous_w = c->wh;
          c->ambiguous_m = wm;
        }
        say(c->msg, sizeof c->msg,
            ": one of them is wrong, and %s fits this car's road load "
            "(%.0f-%.0f Wh/mi; the MPGe means %.1f): check both against the "
            "source.",
            w_ok ? "each" : "neither", c->lo, c->hi, wm);
      } else {
        say(c->msg, sizeof c->msg,
            ": one of them is wrong; check both against the source.");
      }
    }
  }
}

/* Without a range (wheel energies that leave no positive HWFET demand)
 * every ratio passes. */
static int ratio_ok(double eu, double eh, double lo, double hi) {
  const double r = eu / eh;
  return !(lo <= hi) || (r >= lo && r <= hi);
}

/* Pass 2: c against the other cycle o; c_is_udds orders the ratio. */
static void cross_check(cycle_eval *c, const cycle_eval *o, int c_is_udds,
                        double lo, double hi) {
  const double other = isfinite(o->trusted) ? o->trusted : o->kwh_guess;
  if (!isfinite(other)) return;
  const double *pair[2] = {&c->ambiguous_w, &c->ambiguous_m};
  if (isfinite(c->ambiguous_w) && isfinite(o->trusted)) {
    int ok[2];
    for (int i = 0; i < 2; i++)
      ok[i] = c_is_udds ? ratio_ok(*pair[i], other, lo, hi)
                        : ratio_ok(other, *pair[i], lo, hi);
    if (ok[0] != ok[1]) {
      c->flags &= ok[0] ? ~c->bit_wh : ~c->bit_mpge;
      say(c->msg, sizeof c->msg,
          " Against the %s figure (%.1f Wh/mi) only the %s fits, so the %s "
          "is the wrong one.",
          o->name, other, ok[0] ? "Wh/mi" : "MPGe", ok[0] ? "MPGe" : "Wh/mi");
    }
  }
  if (isfinite(c->kwh_guess)) {
    const double r = c_is_udds ? c->kwh_guess / other : other / c->kwh_guess;
    if (!ratio_ok(r, 1.0, lo, hi)) {
      c->kwh_ratio = r;
      c->kwh_other = other;
      c->kwh_other_name = o->name;
    }
  }
  if (c->label && isfinite(o->trusted))
    say(c->msg, sizeof c->msg,
        " The %s figures are likely adjusted too (the 0.7 factor applies to "
        "both cycles), although they stay physically possible.",
        o->name);
}

static int bad_energy(const aev_cycle_wheel_energy *w) {
  return w != NULL && !(isfinite(w->pos_wh_per_mi) && w->pos_wh_per_mi > 0.0 &&
                        isfinite(w->neg_wh_per_mi) && w->neg_wh_per_mi >= 0.0);
}

static void setup(cycle_eval *c, const char *name, double mpge, double wh,
                  int bit_mpge, int bit_wh, const aev_cycle_wheel_energy *we,
                  double eta_min, double mean_mph) {
  memset(c, 0, sizeof *c);
  c->name = name;
  c->mpge = mpge;
  c->wh = wh;
  c->bit_mpge = bit_mpge;
  c->bit_wh = bit_wh;
  c->we = we;
  c->trusted = c->kwh_guess = c->kwh_ratio = c->kwh_other = NAN;
  c->ambiguous_w = c->ambiguous_m = NAN;
  if (we != NULL) {
    c->lo = fmax(0.0, FLOOR_MARGIN * (we->pos_wh_per_mi -
                                      REGEN_RETURN_MAX * we->neg_wh_per_mi));
    c->hi = we->pos_wh_per_mi / eta_min + ACCESSORY_MAX_W / mean_mph;
  }
}

/* What low_finish says "re-derive ... from": the kWh/100 mi reading of a
 * "MPGe" below any BEV's that fits the car, on its own and against the
 * other cycle. */
static double reread(const cycle_eval *c) {
  return c->low && !c->low_both && c->we != NULL && isfinite(c->kwh_guess) &&
                 !isfinite(c->kwh_ratio)
             ? c->kwh_guess
             : NAN;
}

int aev_epa_check(const aev_epa_row *r, const aev_cycle_wheel_energy *udds,
                  const aev_cycle_wheel_energy *hwfet, char *reason,
                  size_t size) {
  return aev_epa_check_reread(r, udds, hwfet, reason, size, NULL);
}

int aev_epa_check_reread(const aev_epa_row *r,
                         const aev_cycle_wheel_energy *udds,
                         const aev_cycle_wheel_energy *hwfet, char *reason,
                         size_t size, double likely_wh_per_mi[2]) {
  if (likely_wh_per_mi != NULL) likely_wh_per_mi[0] = likely_wh_per_mi[1] = NAN;
  if (reason != NULL && size > 0) reason[0] = '\0';
  if (r == NULL || bad_energy(udds) || bad_energy(hwfet)) {
    if (reason != NULL && size > 0)
      snprintf(reason, size, "aev_epa_check: %s",
               r == NULL ? "no row"
                         : "wheel energy must be finite, "
                           "pos > 0 and neg >= 0");
    return -1;
  }
  cycle_eval u, h;
  setup(&u, "UDDS", r->udds_mpge, r->udds_wh_per_mi, AEV_EPA_UDDS_MPGE,
        AEV_EPA_UDDS_WH, udds, ETA_MIN_UDDS, UDDS_MEAN_MPH);
  setup(&h, "HWFET", r->hwfet_mpge, r->hwfet_wh_per_mi, AEV_EPA_HWFET_MPGE,
        AEV_EPA_HWFET_WH, hwfet, ETA_MIN_HWFET, HWFET_MEAN_MPH);
  eval_cycle(&u);
  h.brief = u.low;
  eval_cycle(&h);

  char both[320] = "";
  double lo = NAN, hi = NAN;
  if (udds != NULL && hwfet != NULL) {
    ratio_range(udds, hwfet, &lo, &hi);
    if (isfinite(u.trusted) && isfinite(h.trusted) &&
        !ratio_ok(u.trusted, h.trusted, lo, hi)) {
      u.flags |=
          (isfinite(u.mpge) ? u.bit_mpge : 0) | (isfinite(u.wh) ? u.bit_wh : 0);
      h.flags |=
          (isfinite(h.mpge) ? h.bit_mpge : 0) | (isfinite(h.wh) ? h.bit_wh : 0);
      say(both, sizeof both,
          " UDDS/HWFET: %.1f and %.1f Wh/mi (ratio %.2f) contradict each "
          "other: this car's road load on the two cycles allows a ratio of "
          "%.2f-%.2f; one cycle's figures are wrong, check both.",
          u.trusted, h.trusted, u.trusted / h.trusted, lo, hi);
    }
    cross_check(&u, &h, 1, lo, hi);
    cross_check(&h, &u, 0, lo, hi);
  }
  low_finish(&u, lo, hi);
  low_finish(&h, lo, hi);

  /* c, power: the rating against each cycle's peak at the wheels */
  char power[320] = "";
  int power_flag = 0;
  const double rated_w = r->rated_hp * AEV_EPA_W_PER_HP;
  const aev_cycle_wheel_energy *pk[2] = {udds, hwfet};
  const char *pk_name[2] = {"UDDS", "HWFET"};
  for (int k = 0; k < 2; k++)
    if (pk[k] != NULL && pk[k]->peak_w > 0.0 && isfinite(pk[k]->peak_w) &&
        rated_w < pk[k]->peak_w) {
      power_flag = AEV_EPA_RATED_HP;
      say(power, sizeof power,
          " rated_hp: %.0f hp (%.1f kW) is less than the %.1f kW at the "
          "wheels that %s needs at its hardest point with this test weight "
          "and road load, even with a lossless drive: the car could not "
          "have driven the schedule, so the rating is likely wrong (kW for "
          "hp, a lost digit): check the source.",
          r->rated_hp, rated_w / 1000.0, pk[k]->peak_w / 1000.0, pk_name[k]);
      break; /* the first cycle it fails is enough */
    }
  if (likely_wh_per_mi != NULL) {
    likely_wh_per_mi[0] = reread(&u);
    likely_wh_per_mi[1] = reread(&h);
  }

  const int flags = u.flags | h.flags | power_flag;
  if (flags != 0 && reason != NULL && size > 0) {
    char all[2 * sizeof u.head + 2 * sizeof u.msg + sizeof both +
             sizeof power] = "";
    say(all, sizeof all, "%s%s%s%s%s%s", u.head, u.msg, h.head, h.msg, both,
        power);
    snprintf(reason, size, "%s", all[0] == ' ' ? all + 1 : all); /* each part
                                                          starts with ' ' */
  }
  return flags;
}
