/* fuzz/fuzz_sumo_xml.c - libFuzzer target: the SUMO files aevsim reads
 * itself before SUMO starts (src/io/sumocfg.c, src/app/equip.c).
 *
 * The input is read three ways, as aevsim sumo reads a scenario:
 *   - as a sumocfg (aev_sumocfg_read): on success it names a net file and
 *     holds only non-empty file names, a finite or absent begin and end,
 *     and an absent or positive step length;
 *   - as the one route file of a scenario (aev_vtype_index_build): every
 *     aev.vehicle parameter it records belongs to a vType the index knows,
 *     was written in this file, on a line >= 1, with terminated strings;
 *   - as a net file (aev_net_is_flat), which gives 0 or 1.
 * A rejected input must come with a message naming it. */
#include "fuzz_util.h"

#include <math.h>

#include "app/equip.h"

static void check_name(const char *s, const char *what) {
  FUZZ_CHECK(s != NULL, "%s is NULL", what);
  FUZZ_CHECK(s[0] != '\0', "%s is empty", what);
}

static void check_sumocfg(const char *path) {
  aev_sumocfg cfg;
  aev_error err;
  fuzz_error_init(&err);
  aev_status st = aev_sumocfg_read(path, &cfg, &err);
  fuzz_note(st, &err);
  if (st != AEV_OK) {
    fuzz_check_error(st, &err, path);
    return;
  }
  check_name(cfg.path, "path");
  FUZZ_CHECK(cfg.dir != NULL, "dir is NULL");
  check_name(cfg.net_file, "net_file");
  for (size_t i = 0; i < cfg.n_route_files; i++)
    check_name(cfg.route_files[i], "a route file");
  for (size_t i = 0; i < cfg.n_additional_files; i++)
    check_name(cfg.additional_files[i], "an additional file");
  FUZZ_CHECK(isnan(cfg.begin_s) || isfinite(cfg.begin_s), "begin %g",
             cfg.begin_s);
  FUZZ_CHECK(isnan(cfg.end_s) || isfinite(cfg.end_s), "end %g", cfg.end_s);
  FUZZ_CHECK(isnan(cfg.step_length_s) ||
                 (isfinite(cfg.step_length_s) && cfg.step_length_s > 0.0),
             "step length %g", cfg.step_length_s);
  aev_sumocfg_free(&cfg);
}

static void check_routes(const char *path) {
  char *files[1] = {(char *)path};
  aev_sumocfg cfg;
  memset(&cfg, 0, sizeof cfg);
  cfg.route_files = files;
  cfg.n_route_files = 1;
  aev_vtype_index *idx = NULL;
  aev_error err;
  fuzz_error_init(&err);
  aev_status st = aev_vtype_index_build(&cfg, &idx, &err);
  fuzz_note(st, &err);
  if (st != AEV_OK) {
    fuzz_check_error(st, &err, path);
    FUZZ_CHECK(idx == NULL, "an index returned with an error");
    return;
  }
  FUZZ_CHECK(idx != NULL, "no index and no error");
  size_t n = aev_vtype_index_param_count(idx);
  for (size_t i = 0; i < n; i++) {
    const aev_vtype_param *p = aev_vtype_index_param(idx, i);
    FUZZ_CHECK(p != NULL, "parameter %zu of %zu is NULL", i, n);
    FUZZ_CHECK(p->type_id != NULL && p->value != NULL,
               "parameter %zu: NULL strings", i);
    FUZZ_CHECK(p->file != NULL && strcmp(p->file, path) == 0,
               "parameter %zu written in '%s', not the input", i,
               p->file ? p->file : "(null)");
    FUZZ_CHECK(p->line >= 1, "parameter %zu on line %ld", i, p->line);
    FUZZ_CHECK(aev_vtype_index_has_type(idx, p->type_id),
               "parameter %zu of vType '%s', which the index does not know", i,
               p->type_id);
  }
  FUZZ_CHECK(aev_vtype_index_param(idx, n) == NULL,
             "a parameter past the count");
  aev_vtype_index_free(&idx);
  FUZZ_CHECK(idx == NULL, "free left the handle set");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *path = fuzz_input_path(data, size);
  check_sumocfg(path);
  check_routes(path);
  int flat = aev_net_is_flat(path);
  FUZZ_CHECK(flat == 0 || flat == 1, "aev_net_is_flat gave %d", flat);
  return 0;
}
