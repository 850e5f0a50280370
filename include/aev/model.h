/* aev/model.h - the longitudinal EV model: parameters, state and step
 * functions of every component, and the powertrain that composes them.
 *
 * Everything here is pure: no I/O, no allocation, no globals. SI units
 * throughout, with the unit in the name (speed_mps, torque_nm, power_w, ...).
 * A step is a function of (parameters, state, input, dt) and writes a new
 * state and an output record; it cannot fail, and every saturation it
 * applies is reported as a flag in the output (see AEV_LIMIT_*).
 *
 * Sign conventions: battery current and power are positive when discharging;
 * motor torque and power are positive when motoring, negative when generating;
 * forces along the direction of travel are positive. */
#ifndef AEV_MODEL_H
#define AEV_MODEL_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define AEV_GRAVITY_MPS2 9.80665
#define AEV_MAP_MAX 24 /* points per axis of the motor efficiency map */
#define AEV_OCV_MAX 32 /* points of the open-circuit-voltage table */

/* ---- limit flags: which saturation was active during a step ------------ */
enum {
  AEV_LIMIT_PEDAL = 1u << 0,         /* driver output clamped to [-1, 1] */
  AEV_LIMIT_TORQUE = 1u << 1,        /* motor at its maximum torque */
  AEV_LIMIT_MOTOR_POWER = 1u << 2,   /* motor at its maximum power */
  AEV_LIMIT_MOTOR_SPEED = 1u << 3,   /* motor at or beyond maximum speed */
  AEV_LIMIT_BATTERY_POWER = 1u << 4, /* battery at its deliverable power */
  AEV_LIMIT_CURRENT = 1u << 5,       /* battery current limit */
  AEV_LIMIT_SOC = 1u << 6,           /* SoC window stopped the request */
  AEV_LIMIT_REGEN = 1u << 7,         /* regen torque/power/charge limit */
  AEV_LIMIT_FRICTION = 1u << 8,      /* friction brake at its force limit */
  AEV_LIMIT_TRACKING = 1u << 9       /* imposed motion could not be met */
};
/* Bit positions, for per-flag arrays (aev_run_summary.limit_time_s). */
#define AEV_LIMIT_FRICTION_BIT 8
/* Flags that mean "the vehicle was at a limit" (all but the pedal clamp). */
#define AEV_LIMIT_ANY 0x3FEu

/* Writes a '|'-separated list of flag names into buf (e.g. "torque|soc"),
 * or "" for none. Returns buf. */
char *aev_limit_format(uint32_t flags, char *buf, int size);

/* ---- driver: PI speed controller, paper eq. (1) ------------------------ */
typedef struct {
  double kp_per_mps;        /* m_a: pedal per m/s of speed error */
  double ki_per_m;          /* m_b: pedal per metre of integrated error */
  double ff_pedal_per_mps2; /* feed-forward pedal per m/s^2 of target
                               acceleration; 0 = the paper's pure PI */
} aev_driver_params;

typedef struct {
  double integral_m; /* integral of (target - actual) speed */
} aev_driver_state;

/* Returns the pedal in [-1, 1]: > 0 accelerator, < 0 brake. Anti-windup by
 * conditional integration: the integral is frozen while the output is
 * saturated and the error would push it further. *clamped is set to 1 when
 * the raw output was outside [-1, 1] (may be NULL). */
double aev_driver_step(const aev_driver_params *p, aev_driver_state *s,
                       double target_speed_mps, double actual_speed_mps,
                       double target_accel_mps2, double dt_s, int *clamped);

/* ---- motor ------------------------------------------------------------- */
typedef struct {
  int n_speed, n_torque;                /* 0 = no map: constant efficiency */
  double speed_radps[AEV_MAP_MAX];      /* strictly increasing, >= 0 */
  double torque_nm[AEV_MAP_MAX];        /* strictly increasing, >= 0 (|T|) */
  double eff[AEV_MAP_MAX][AEV_MAP_MAX]; /* eff[i_torque][i_speed], (0, 1] */
} aev_efficiency_map;

/* A physical loss model of motor and inverter, in place of an efficiency:
 * with torque T and speed w, loss = fixed + copper T^2 + iron |w|^k while
 * the motor carries torque (none at T = 0: a coasting motor's drag is part
 * of the body's road load). Motoring draws P_mech + loss; generating
 * returns |P_mech| - loss, and draws the difference from the bus when the
 * loss is larger. */
typedef struct {
  int enabled;
  double fixed_w;          /* inverter switching and control */
  double copper_w_per_nm2; /* I^2 R, with I proportional to T */
  double iron_w_per_radps_k;
  double iron_exponent; /* k: 1 hysteresis .. 2 eddy currents */
  double generic_scale; /* > 0: made by aev_motor_losses_generic */
  /* > 0: the generic model's losses are those of a reference machine of
   * this peak power for each drive unit, whatever the envelope's peak;
   * 0: they scale with the envelope */
  double generic_reference_power_w;
  /* Drive units sharing the torque (2: a motor on each axle, each half
   * the peak torque and power; the coefficients above are those of all of
   * them together). Below one unit's peak torque the cheaper of "one unit
   * carries it all, the other idles" and "both carry half" is taken, as
   * two-motor cars split torque; an idling unit's drag is in the road load
   * like any coasting motor's. 0 or 1: one unit. */
  int units;
} aev_motor_losses;

/* A measured loss map of motor and inverter over torque x speed, both
 * quadrants: the torque axis runs from generating (< 0) to motoring
 * (> 0) for forward rotation; loss_w[i_torque][i_speed] >= 0, interpolated
 * bilinearly and clamped at the edges. Used like the loss model: no loss
 * at T = 0 (the coasting drag is in the road load). */
typedef struct {
  int n_speed, n_torque;           /* 0 = none */
  double speed_radps[AEV_MAP_MAX]; /* strictly increasing, >= 0 */
  double torque_nm[AEV_MAP_MAX];   /* strictly increasing, any sign */
  double loss_w[AEV_MAP_MAX][AEV_MAP_MAX];
} aev_loss_map;

typedef struct {
  double max_torque_nm;       /* peak torque, constant up to base speed */
  double max_power_w;         /* peak power, constant above base speed */
  double rated_torque_nm;     /* continuous rating (reported, Table 3) */
  double rated_power_w;       /* continuous rating (reported, Table 3) */
  double rated_speed_radps;   /* continuous rating (reported, Table 3) */
  double max_speed_radps;     /* no torque at or beyond this speed */
  double efficiency;          /* constant efficiency, used without a map */
  double regen_max_torque_nm; /* generating torque limit (magnitude) */
  double regen_max_power_w;   /* generating mechanical power limit */
  aev_efficiency_map map;
  aev_motor_losses losses; /* when enabled, used instead of map/efficiency */
  aev_loss_map loss_map;   /* when given, used instead of all the above */
} aev_motor_params;

/* The generic loss model of a motor with this envelope (docs/model.md
 * section 2.1), for each of `units` drive units (1 or 2), as shares of one
 * unit's peak power P_u: copper losses at the unit's peak torque
 * AEV_LOSS_COPPER_SHARE P_u, iron losses at the base speed
 * AEV_LOSS_IRON_SHARE P_u (k = 1.5), fixed inverter losses
 * AEV_LOSS_FIXED_SHARE P_u; all times scale (1 = nominal). P_u is
 * reference_power_w when > 0 (a reference machine, at the envelope's base
 * speed, whatever the envelope's peak power), else max_power_w / units.
 * Nominal: 92 % at the corner point, about 94 % at a third of peak torque
 * and 60 % of base speed, about 90 % at 3 % of peak power. Sets units. */
#define AEV_LOSS_COPPER_SHARE 0.08
#define AEV_LOSS_IRON_SHARE 0.005
#define AEV_LOSS_FIXED_SHARE 0.0015
void aev_motor_losses_generic(double max_torque_nm, double max_power_w,
                              double scale, double reference_power_w, int units,
                              aev_motor_losses *out);
/* Loss (W) at an operating point: the loss map, else the loss model; 0
 * without either, or at T = 0. */
double aev_motor_loss_w(const aev_motor_params *p, double torque_nm,
                        double speed_radps);

/* Base (corner) speed of the peak envelope: max_power / max_torque. */
double aev_motor_base_speed_radps(const aev_motor_params *p);
/* Peak motoring torque available at a speed (>= 0); 0 at/after max speed. */
double aev_motor_max_torque_nm(const aev_motor_params *p, double speed_radps);
/* Efficiency at |torque| and |speed|: the map (bilinear, clamped at its
 * edges) or the constant. Same table for motoring and generating. With a
 * loss model the quadrant matters: torque and speed of opposite signs (or a
 * negative torque at standstill) is generating; the efficiency is then
 * (|P| - loss) / |P| (0 when the loss is larger), and P / (P + loss) when
 * motoring; 1 at zero mechanical power. */
double aev_motor_efficiency(const aev_motor_params *p, double torque_nm,
                            double speed_radps);
/* Electrical power for a mechanical power at an operating point (eq. 5
 * generalised): motoring P_mech / eta, generating P_mech * eta; with a loss
 * model or a loss map P_mech + loss in both quadrants, so a torque held at
 * standstill costs its loss and generating below the loss draws power. */
double aev_motor_electrical_power_w(const aev_motor_params *p, double torque_nm,
                                    double speed_radps, double mech_power_w);

/* ---- transmission: single gear, eq. (7) -------------------------------- */
typedef struct {
  double gear_ratio; /* motor speed / wheel speed */
  double efficiency; /* applied in the direction power flows */
} aev_transmission_params;

/* Wheel torque for a motor torque: motoring T*G*eta, generating T*G/eta. */
double aev_transmission_wheel_torque_nm(const aev_transmission_params *p,
                                        double motor_torque_nm);
/* Motor torque needed for a wheel torque (inverse of the above). */
double aev_transmission_motor_torque_nm(const aev_transmission_params *p,
                                        double wheel_torque_nm);

/* ---- body: eq. (8)-(10), grade, rotating mass --------------------------- */
typedef struct {
  double mass_kg;
  double wheel_radius_m;
  /* Coast-down (road-load) form: when set, F = a + b v + c v^2 on level
   * road replaces eq. (9)-(10); a and b scale with cos(grade). b may be
   * negative, as some measured coast-downs give. */
  int coastdown;
  double coast_a_n, coast_b_n_per_mps, coast_c_n_per_mps2;
  double frontal_area_m2;
  double drag_coefficient;
  double rolling_f0;           /* eq. (9), dimensionless */
  double rolling_f1;           /* eq. (9), per (km/h / 100) */
  double rolling_f4;           /* eq. (9), per (km/h / 100)^4 */
  double air_density_kg_m3;    /* 1.2255 reproduces eq. (10)'s 21.15 */
  double rotating_mass_factor; /* inertial mass = factor * mass; 1 = none */
  double gravity_mps2;
} aev_body_params;

typedef struct {
  double rolling_n; /* >= 0, opposes motion */
  double aero_n;    /* >= 0, opposes motion (still air) */
  double grade_n;   /* m g sin(theta): > 0 uphill */
} aev_road_load;

/* grade is rise over run (0.05 = 5 %). */
aev_road_load aev_body_road_load(const aev_body_params *p, double speed_mps,
                                 double grade);
double aev_body_inertial_mass_kg(const aev_body_params *p);

/* ---- battery: eq. (2)-(4) with an OCV table and current/SoC limits ------ */
typedef struct {
  double capacity_ah;
  double nominal_voltage_v;    /* OCV when the table is empty */
  int n_ocv;                   /* 0 = constant nominal_voltage_v */
  double ocv_soc[AEV_OCV_MAX]; /* strictly increasing in [0, 1] */
  double ocv_v[AEV_OCV_MAX];
  double internal_resistance_ohm;
  double coulombic_efficiency; /* eta of eq. (2), applied to charge */
  double max_discharge_current_a;
  double max_charge_current_a; /* magnitude */
  double min_voltage_v;        /* terminal voltage floor (0 = none) */
  double max_voltage_v;        /* terminal voltage ceiling (0 = none) */
  double soc_initial;          /* state of charge at the start of a run */
  double soc_min;              /* no discharge at or below */
  double soc_max;              /* no charge at or above */
} aev_battery_params;

typedef struct {
  double soc;
} aev_battery_state;

typedef struct {
  double current_a; /* > 0 discharge */
  double voltage_v; /* terminal, eq. (3) */
  double ocv_v;
  double power_w;          /* terminal power V*I, eq. (4) integrand */
  double chemical_power_w; /* OCV*I (OCV*eta_c*I when charging): what
                              leaves the store */
  double loss_w;           /* R*I^2, plus the coulombic loss on charge */
  uint32_t flags;          /* AEV_LIMIT_BATTERY_POWER | CURRENT | SOC */
} aev_battery_output;

double aev_battery_ocv_v(const aev_battery_params *p, double soc);
/* Largest terminal discharge power (>= 0) and charge power (>= 0, a
 * magnitude) the battery can deliver/accept over the next dt, from its OCV,
 * resistance, current and voltage limits and the SoC window. The flags
 * (may be NULL) say which limit sets each: AEV_LIMIT_SOC, _CURRENT or
 * _BATTERY_POWER. */
void aev_battery_power_limits(const aev_battery_params *p,
                              const aev_battery_state *s, double dt_s,
                              double *max_discharge_w, double *max_charge_w,
                              uint32_t *discharge_flag, uint32_t *charge_flag);
/* Draws power_w at the terminals (> 0 discharge) for dt: solves
 * R I^2 - OCV I + P = 0 for I, saturates to the limits above (flagged),
 * and counts ampere-hours, eq. (2). */
void aev_battery_step(const aev_battery_params *p, aev_battery_state *s,
                      double power_w, double dt_s, aev_battery_output *out);

/* ---- brakes and regeneration -------------------------------------------- */
typedef struct {
  double max_friction_force_n; /* Table 2: 800 N */
  double regen_efficiency;     /* share of braking energy that should reach
                                  the battery as charge (Table 2: 0.5) */
  double regen_share; /* > 0 instead: regen takes this share of the braking
                         force (a blended-brake controller) and the bus gets
                         what the drive's losses leave; regen_efficiency is
                         then unused (0 when loaded from XML) */
  int regen_enabled;  /* 0 = all braking by friction */
  double regen_fade_low_mps;    /* regen 0 at or below this speed */
  double regen_fade_high_mps;   /* regen full at or above this speed */
  double full_pedal_decel_mps2; /* brake demand at pedal -1 = mass * this */
} aev_brake_params;

/* ---- the whole powertrain ------------------------------------------------ */
typedef struct {
  aev_body_params body;
  aev_transmission_params transmission;
  aev_motor_params motor;
  aev_battery_params battery;
  aev_brake_params brakes;
  double auxiliary_power_w; /* constant accessory draw at the terminals */
} aev_powertrain_params;

typedef struct {
  double time_s;
  double speed_mps;
  double distance_m;
  aev_battery_state battery;
} aev_powertrain_state;

typedef enum {
  AEV_DEMAND_PEDAL, /* pedal in [-1, 1] from a driver */
  AEV_DEMAND_ACCEL  /* imposed acceleration (exact driver, SUMO coupling) */
} aev_demand_mode;

typedef struct {
  aev_demand_mode mode;
  double pedal;      /* AEV_DEMAND_PEDAL */
  double accel_mps2; /* AEV_DEMAND_ACCEL */
  double grade;      /* rise over run */
  int traction_cut;  /* 1 = no traction power allowed (empty battery
                        policy of a caller); braking still works */
} aev_powertrain_input;

typedef struct {
  double accel_mps2;
  double speed_mps;        /* at the end of the step */
  double wheel_force_n;    /* drive (> 0) or regen (< 0) at the wheels */
  double friction_force_n; /* friction brake, >= 0 */
  double demand_force_n;   /* what was asked at the wheels (signed) */
  aev_road_load road;      /* evaluated at the start-of-step speed */
  double motor_torque_nm;
  double motor_speed_radps;  /* step average */
  double motor_mech_power_w; /* T * omega, signed */
  double motor_elec_power_w; /* signed, > 0 drawn from the bus */
  double motor_current_a;    /* eq. (6): P_elec / V */
  double motor_efficiency;
  double motor_loss_w;
  double transmission_loss_w;
  double wheel_power_w;    /* wheel_force * step-average speed */
  double friction_power_w; /* dissipated, >= 0 */
  double road_power_w;     /* rolling + aero + grade work rate */
  double avg_speed_mps;    /* (v0 + v1) / 2: the speed all work is taken at */
  double aux_power_w;
  double regen_power_w; /* electrical power into the bus, >= 0 */
  aev_battery_output battery;
  uint32_t flags;
} aev_powertrain_output;

/* One step of dt. The state advances to the end of the step; forces are held
 * over the step and work is taken at the step-average speed, so that the
 * energy bookkeeping closes exactly (see docs/model.md). */
void aev_powertrain_step(const aev_powertrain_params *p,
                         aev_powertrain_state *s,
                         const aev_powertrain_input *in, double dt_s,
                         aev_powertrain_output *out);

/* Largest acceleration and braking deceleration the powertrain
 * can deliver over the next step at the present state and grade: motor
 * envelope, battery deliverable power, regen and friction limits, road load.
 * The acceleration is negative when even full power cannot hold the
 * present speed (a steep climb); the deceleration is >= 0. Braking is
 * rated at the present speed or 1 m/s, whichever is higher: a
 * stopped vehicle reports what it can brake once moving. For the SUMO
 * coupling. */
void aev_powertrain_accel_limits(const aev_powertrain_params *p,
                                 const aev_powertrain_state *s, double grade,
                                 double dt_s, int traction_cut,
                                 double *max_accel_mps2,
                                 double *max_decel_mps2);

/* Top speed on level road in still air (m/s): where the peak envelope meets
 * the road load, or the motor's maximum speed, whichever is lower. */
double aev_powertrain_top_speed_mps(const aev_powertrain_params *p);

/* The speed on level road in still air (m/s) up to which the peak envelope
 * leaves at least accel_mps2 (>= 0) of acceleration over the road load; 0
 * gives the top speed. */
double aev_powertrain_speed_for_accel_mps(const aev_powertrain_params *p,
                                          double accel_mps2);

#ifdef __cplusplus
}
#endif
#endif
