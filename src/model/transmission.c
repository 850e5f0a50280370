/* transmission.c - single fixed gear, eq. (7); the loss is applied in the
 * direction power flows (motor to wheel when motoring, wheel to motor when
 * generating). */
#include "aev/model.h"

double aev_transmission_wheel_torque_nm(const aev_transmission_params *p,
                                        double motor_torque_nm) {
  double t = motor_torque_nm * p->gear_ratio;
  return motor_torque_nm >= 0.0 ? t * p->efficiency : t / p->efficiency;
}

double aev_transmission_motor_torque_nm(const aev_transmission_params *p,
                                        double wheel_torque_nm) {
  double t = wheel_torque_nm / p->gear_ratio;
  return wheel_torque_nm >= 0.0 ? t / p->efficiency : t * p->efficiency;
}
