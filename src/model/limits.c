/* limits.c - printable names of the AEV_LIMIT_* flags. */
#include <string.h>

#include "aev/model.h"

static const char *const limit_names[] = {
    "pedal",   "torque", "motor_power", "motor_speed", "battery_power",
    "current", "soc",    "regen",       "friction",    "tracking"};

char *aev_limit_format(uint32_t flags, char *buf, int size) {
  int used = 0;
  if (size <= 0) return buf;
  buf[0] = '\0';
  for (unsigned i = 0; i < sizeof limit_names / sizeof limit_names[0]; i++) {
    if (!(flags & (1u << i))) continue;
    size_t len = strlen(limit_names[i]);
    if (used + (used ? 1 : 0) + (int)len + 1 > size) break;
    if (used) buf[used++] = '|';
    memcpy(buf + used, limit_names[i], len + 1);
    used += (int)len;
  }
  return buf;
}
