/* app/equip.h - which SUMO vehicles get a powertrain, and which one.
 *
 * Rules are tried in the order given on the command line, first match wins:
 *   --equip-type ID=FILE    ID a vType id: the vehicles whose vType is ID
 *                           (what SUMO reports, exactly); or a
 *                           vTypeDistribution id from the scenario's files:
 *                           the vehicles declared with type="ID" there (on
 *                           their <vehicle> or <trip>, or on the <flow> that
 *                           made them), whatever member vType SUMO drew for
 *                           them - not those declared with a member vType. A
 *                           vehicle the files do not declare (e.g. added by
 *                           another TraCI client) matches when its vType is
 *                           a member of distribution ID.
 *   --equip-prob P=FILE     each vehicle with probability P, decided by a hash
 *                           of (seed, vehicle id): the same vehicles in every
 *                           run and backend, whatever the departure order
 *   --equip-ids A,B,...=FILE  those vehicle ids
 * then a vType parameter <param key="aev.vehicle" value="FILE"/> of the
 * vehicle's type (FILE relative to the sumocfg's folder), then --vehicle F,
 * which equips every vehicle of vClass "passenger". */
#ifndef AEV_APP_EQUIP_H
#define AEV_APP_EQUIP_H

#include <stddef.h>
#include <stdint.h>

#include "aev/status.h"

/* The parts of a .sumocfg the coupling needs. Paths are resolved against the
 * sumocfg's folder. Times are NAN when the file does not set them. */
typedef struct {
  char *path; /* the sumocfg itself */
  char *dir;  /* its folder */
  char *net_file;
  char **route_files;
  size_t n_route_files;
  char **additional_files;
  size_t n_additional_files;
  double begin_s, end_s, step_length_s;
} aev_sumocfg;

/* Reads path; on failure (cannot open, not XML, not a <configuration>, no
 * net-file) returns an error naming the file (and line). */
aev_status aev_sumocfg_read(const char *path, aev_sumocfg *out, aev_error *err);
void aev_sumocfg_free(aev_sumocfg *c);
/* SUMO's command line wins over its configuration: a --net-file (-n),
 * --route-files (-r) or --additional-files (-a) among args (the words
 * passed to SUMO) replaces the file's, with its paths as given (relative to
 * the working directory, as SUMO reads them), and a --begin (-b) or --end
 * (-e) replaces its begin or end time (an error when it is not a time). */
aev_status aev_sumocfg_apply_args(aev_sumocfg *c, const char *const *args,
                                  int n, aev_error *err);

/* 1 when every lane of the net lies at one height (every shape point's z
 * equal, a missing z being 0): SUMO's slope is then 0 everywhere and need
 * not be asked for. 0 when it is not, or the file cannot be read. */
int aev_net_is_flat(const char *net_path);

/* vTypes and vTypeDistributions declared in the route and additional files
 * of a scenario (streamed with xmlTextReader: route files can be large), and
 * the type attribute of each <vehicle>, <trip> and <flow> there. */
typedef struct aev_vtype_index aev_vtype_index;

/* A vType's <param key="aev.vehicle" value="..."/>, where it was written
 * (file is owned by the index's list of files). */
typedef struct {
  char *type_id;
  char *value;
  const char *file;
  long line;
} aev_vtype_param;

aev_status aev_vtype_index_build(const aev_sumocfg *cfg, aev_vtype_index **out,
                                 aev_error *err);
void aev_vtype_index_free(aev_vtype_index **idx);
/* The aev.vehicle parameters of the vTypes, in file order. */
size_t aev_vtype_index_param_count(const aev_vtype_index *idx);
const aev_vtype_param *aev_vtype_index_param(const aev_vtype_index *idx,
                                             size_t i);
/* An aev.vehicle value as a path: relative values are relative to the
 * sumocfg's folder, as when a vehicle is matched. */
const char *aev_equip_param_path(const char *cfg_dir, const char *value,
                                 char *buf, size_t buf_size);
int aev_vtype_index_has_type(const aev_vtype_index *idx, const char *id);
int aev_vtype_index_has_distribution(const aev_vtype_index *idx,
                                     const char *id);
/* 1 if vType type_id is a member of distribution dist_id. */
int aev_vtype_index_in_distribution(const aev_vtype_index *idx,
                                    const char *type_id, const char *dist_id);
/* The vTypeDistribution a vehicle was declared with in the scenario's files
 * (type="D" on its <vehicle>/<trip>, or on the <flow> that made it), or NULL.
 * A flow's vehicles are "<flow id>.<n>", n decimal digits; a <vehicle> or
 * <trip> of that very id comes first. The string is owned by idx. */
const char *aev_vtype_index_declared_distribution(const aev_vtype_index *idx,
                                                  const char *vehicle_id);

typedef struct aev_equip_rules aev_equip_rules;

aev_status aev_equip_rules_create(uint64_t seed, aev_equip_rules **out,
                                  aev_error *err);
void aev_equip_rules_free(aev_equip_rules **r);
/* spec is the option's argument ("ID=FILE", "P=FILE", "A,B=FILE"); errors
 * name the option and say what is wrong (AEV_ERR_ARGUMENT). */
aev_status aev_equip_add_type(aev_equip_rules *r, const char *spec,
                              aev_error *err);
aev_status aev_equip_add_prob(aev_equip_rules *r, const char *spec,
                              aev_error *err);
aev_status aev_equip_add_ids(aev_equip_rules *r, const char *spec,
                             aev_error *err);
/* --vehicle FILE: every passenger-class vehicle not matched before. */
aev_status aev_equip_set_default(aev_equip_rules *r, const char *file,
                                 aev_error *err);
/* Whether any way of equipping was given (rules, default). The vType
 * parameter is always consulted but does not count here. */
int aev_equip_has_rules(const aev_equip_rules *r);

/* Every --equip-type ID must be a vType or distribution of the scenario,
 * else AEV_ERR_ARGUMENT "--equip-type X=F: no vType or vTypeDistribution 'X'
 * in <files>". type_known (may be NULL) is asked about ids not in idx (e.g.
 * SUMO's built-in DEFAULT_VEHTYPE); it returns 1 if the id exists. */
aev_status aev_equip_check(const aev_equip_rules *r, const aev_vtype_index *idx,
                           int (*type_known)(void *ctx, const char *type_id),
                           void *ctx, aev_error *err);

/* How many ids of the --equip-ids rules are no vehicle, trip or flow member
 * ("FLOW.N") declared in idx's files (0 without files), and *first (may be
 * NULL) one of them: a typo equips nothing, silently, unless a TraCI client
 * adds a vehicle of that id at run time. */
size_t aev_equip_undeclared_ids(const aev_equip_rules *r,
                                const aev_vtype_index *idx, const char **first);

/* The vehicle file for a departing vehicle, or NULL when it is not
 * equipped. aev_param is the vType's "aev.vehicle" value ("" if none); a
 * returned path from it is resolved against cfg_dir into buf. The returned
 * pointer is owned by r or is buf. */
const char *aev_equip_match(const aev_equip_rules *r,
                            const aev_vtype_index *idx, const char *cfg_dir,
                            const char *vehicle_id, const char *type_id,
                            const char *vclass, const char *aev_param,
                            char *buf, size_t buf_size);

#endif
