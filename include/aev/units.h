/* aev/units.h - the exact conversions to SI that the library and the CLI use,
 * in one place. Each is how many of the first unit make one of
 * the second: AEV_MPS_PER_MPH is the m/s in 1 mph. */
#ifndef AEV_UNITS_H
#define AEV_UNITS_H

#define AEV_MPS_PER_MPH 0.44704  /* exact: 1609.344 m / 3600 s */
#define AEV_M_PER_MI 1609.344    /* exact: the international mile */
#define AEV_KMH_PER_MPS 3.6      /* exact */
#define AEV_KG_PER_LB 0.45359237 /* exact: the international pound */
/* exact: one pound (0.45359237 kg) under standard gravity (9.80665 m/s2) */
#define AEV_N_PER_LBF 4.4482216152605
#define AEV_PI 3.14159265358979323846
#define AEV_RAD_PER_DEG (AEV_PI / 180.0)
#define AEV_RADPS_PER_RPM (AEV_PI / 30.0)

#endif
