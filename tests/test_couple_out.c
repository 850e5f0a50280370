/* test_couple_out.c - the output files of a coupled SUMO run: the CSV
 * headers and rows (RFC 4180 quoting), battery.xml against SUMO 1.15's
 * layout and through libxml2, empty and cut-short runs, and the error
 * paths (output folder is a file, a full disk, misuse). */
#define _POSIX_C_SOURCE 200809L

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h> /* after the four above, which it needs */

#include "test_util.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <libxml/parser.h>
#include <libxml/tree.h>

#include "aev/model.h"
#include "io/couple_out.h"

#define ODD_ID "a&\"b'<>"

/* ---- helpers ---- */

static void assert_text(const char *got, const char *want) {
  if (strcmp(got, want) != 0) {
    print_error("got:\n%s\nwant:\n%s\n", got, want);
    fail();
  }
}

static void tmp_dir(char *buf, size_t size, const char *name) {
  snprintf(buf, size, "%s/test_couple_out_%s", AEV_TEST_TMPDIR, name);
}

static void file_in(char *buf, size_t size, const char *dir, const char *name) {
  snprintf(buf, size, "%s/%s", dir, name);
}

/* The whole file as a string; the caller frees it. */
static char *slurp(const char *dir, const char *name) {
  char path[1024];
  file_in(path, sizeof path, dir, name);
  FILE *fp = fopen(path, "rb");
  if (!fp) {
    print_error("%s: cannot open\n", path);
    fail();
  }
  char *text = NULL;
  size_t len = 0, cap = 0;
  for (;;) {
    if (len + 4096 + 1 > cap) {
      cap = cap ? 2 * cap : 8192;
      text = realloc(text, cap);
      assert_non_null(text);
    }
    size_t n = fread(text + len, 1, cap - len - 1, fp);
    len += n;
    if (n == 0) break;
  }
  fclose(fp);
  text[len] = '\0';
  return text;
}

static void remove_outputs(const char *dir) {
  static const char *const names[] = {"soc-trace.csv", "battery.xml",
                                      "vehicles.csv", "strandings.csv",
                                      "run.json"};
  char path[1024];
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
    file_in(path, sizeof path, dir, names[i]);
    remove(path);
  }
  rmdir(dir);
}

static aev_couple_out *open_ok(const char *dir) {
  aev_couple_out *o = NULL;
  aev_error err = {0};
  aev_status st = aev_couple_out_open(dir, &o, &err);
  if (st != AEV_OK) {
    print_error("%s: %s\n", dir, err.message);
    fail();
  }
  assert_non_null(o);
  return o;
}

static void ok(aev_status st, const aev_error *err) {
  if (st != AEV_OK) {
    print_error("%s: %s\n", aev_status_name(st), err->message);
    fail();
  }
}

/* Closes as a run that went to its end does. */
static void close_ok(aev_couple_out **o) {
  aev_error err = {0};
  aev_couple_out_set_end(*o, 1, "", 0.0, 0, 0);
  ok(aev_couple_out_close(o, &err), &err);
  assert_null(*o);
}

/* The brief's SUMO example: vehicle 9 at 10 s. */
static aev_couple_sample sample_9(void) {
  aev_couple_sample s = {0};
  s.time_s = 10.0;
  s.id = "9";
  s.speed_mps = 11.5478;
  s.accel_mps2 = 0.46;
  s.grade = 0.01;
  s.motor_torque_nm = 120.5;
  s.motor_speed_radps = 400.25;
  s.battery_current_a = 50.125;
  s.battery_voltage_v = 350.5;
  s.battery_power_w = 17568.3125;
  s.soc = 0.5;
  s.accel_limit_mps2 = 2.5;
  s.decel_limit_mps2 = 4.5;
  s.limit_binding = 1;
  s.flags = AEV_LIMIT_TORQUE | AEV_LIMIT_SOC;
  s.energy_consumed_wh = 3.554;
  s.total_consumed_wh = 42.587;
  s.total_regenerated_wh = 1.03;
  s.actual_capacity_wh = 17458.432;
  s.max_capacity_wh = 35000.0;
  s.x_m = 289.4;
  s.y_m = 201.6;
  s.lane_id = "C1B1_0";
  s.lane_pos_m = 103.4;
  s.time_stopped_s = 0.0;
  return s;
}

/* Outputs with one finished step: the 10 s step and its sample of vehicle
 * 9, marked done. */
static aev_couple_out *open_one_step(const char *dir) {
  aev_couple_out *o = open_ok(dir);
  aev_error err = {0};
  aev_couple_sample s = sample_9();
  ok(aev_couple_out_mark(o, &err), &err);
  ok(aev_couple_out_timestep(o, 10.0, &err), &err);
  ok(aev_couple_out_sample(o, &s, &err), &err);
  ok(aev_couple_out_mark(o, &err), &err);
  return o;
}

/* A stopped vehicle with every XML and CSV special character in its id. */
static aev_couple_sample sample_odd(double time_s) {
  aev_couple_sample s = {0};
  s.time_s = time_s;
  s.id = ODD_ID;
  s.accel_mps2 = -0.25;
  s.motor_torque_nm = -10.25;
  s.battery_current_a = -5.5;
  s.battery_voltage_v = 360.0;
  s.battery_power_w = -1980.0;
  s.soc = 0.49;
  s.accel_limit_mps2 = 2.5;
  s.decel_limit_mps2 = 4.5;
  s.energy_consumed_wh = -0.55;
  s.total_consumed_wh = 10.0;
  s.total_regenerated_wh = 2.0;
  s.actual_capacity_wh = 17150.0;
  s.max_capacity_wh = 35000.0;
  s.lane_id = "l&\"1";
  s.lane_pos_m = 5.0;
  for (int k = 0; k < 10; k++)
    s.time_stopped_s += 0.1; /* 0.9999999999999999 */
  return s;
}

static const char *attr(xmlNode *n, const char *name, char *buf, size_t size) {
  xmlChar *v = xmlGetProp(n, (const xmlChar *)name);
  if (!v) {
    print_error("<%s> has no attribute %s\n", (const char *)n->name, name);
    fail();
  }
  snprintf(buf, size, "%s", (const char *)v);
  xmlFree(v);
  return buf;
}

static void assert_attr(xmlNode *n, const char *name, const char *want) {
  char buf[256];
  assert_text(attr(n, name, buf, sizeof buf), want);
}

/* The element children of n named name, up to max. */
static int children(xmlNode *n, const char *name, xmlNode **out, int max) {
  int count = 0;
  for (xmlNode *c = n->children; c; c = c->next) {
    if (c->type != XML_ELEMENT_NODE) continue;
    if (strcmp((const char *)c->name, name) != 0) {
      print_error("unexpected <%s> in <%s>\n", (const char *)c->name,
                  (const char *)n->name);
      fail();
    }
    if (count < max) out[count] = c;
    count++;
  }
  return count;
}

static xmlDoc *parse_battery(const char *dir) {
  char path[1024];
  file_in(path, sizeof path, dir, "battery.xml");
  xmlDoc *doc = xmlReadFile(path, NULL, XML_PARSE_NONET);
  if (!doc) {
    print_error("%s: not well-formed XML\n", path);
    fail();
  }
  xmlNode *root = xmlDocGetRootElement(doc);
  assert_non_null(root);
  assert_string_equal((const char *)root->name, "battery-export");
  return doc;
}

/* ---- battery.xml ---- */

/* The layout byte for byte: SUMO 1.15's own output for this vehicle, with
 * our comment in place of SUMO's. */
static void test_battery_xml_is_sumo_layout(void **state) {
  (void)state;
  char dir[512];
  tmp_dir(dir, sizeof dir, "golden");
  aev_couple_out *o = open_ok(dir);
  aev_error err = {0};
  aev_couple_sample s = sample_9();
  ok(aev_couple_out_timestep(o, 10.0, &err), &err);
  ok(aev_couple_out_sample(o, &s, &err), &err);
  close_ok(&o);

  char *xml = slurp(dir, "battery.xml");
  assert_text(
      xml,
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "\n"
      "<!-- generated by aevsim in the layout of SUMO's battery output; "
      "energies are the aevsim powertrain's battery terminal energies in Wh "
      "-->\n"
      "\n"
      "<battery-export>\n"
      "    <timestep time=\"10.00\">\n"
      "        <vehicle id=\"9\" energyConsumed=\"3.55\" "
      "totalEnergyConsumed=\"42.59\" totalEnergyRegenerated=\"1.03\" "
      "actualBatteryCapacity=\"17458.43\" maximumBatteryCapacity=\"35000.00\" "
      "chargingStationId=\"NULL\" energyCharged=\"0.00\" "
      "energyChargedInTransit=\"0.00\" energyChargedStopped=\"0.00\" "
      "speed=\"11.55\" acceleration=\"0.46\" x=\"289.40\" y=\"201.60\" "
      "lane=\"C1B1_0\" posOnLane=\"103.40\" timeStopped=\"0\"/>\n"
      "    </timestep>\n"
      "</battery-export>\n");
  free(xml);
  remove_outputs(dir);
}

/* ---- a run: several timesteps, vehicles and an event ---- */

static void test_run_files(void **state) {
  (void)state;
  char base[512], mid[600], dir[700];
  tmp_dir(base, sizeof base, "run");
  snprintf(mid, sizeof mid, "%s/a", base);
  snprintf(dir, sizeof dir, "%s/b/", mid); /* mkdir -p, trailing slash */
  aev_couple_out *o = open_ok(dir);
  aev_error err = {0};

  ok(aev_couple_out_timestep(o, 0.0, &err), &err); /* no samples */
  ok(aev_couple_out_timestep(o, 1.0, &err), &err);
  aev_couple_sample s1 = sample_9();
  s1.time_s = 1.0;
  s1.id = "ev,1";
  ok(aev_couple_out_sample(o, &s1, &err), &err);
  aev_couple_sample s2 = sample_odd(1.0);
  ok(aev_couple_out_sample(o, &s2, &err), &err);

  ok(aev_couple_out_timestep(o, 2.0, &err), &err);
  s1.time_s = 2.0;
  s1.speed_mps = 12.0;
  s1.accel_mps2 = 0.5;
  s1.flags = AEV_LIMIT_BATTERY_POWER;
  s1.limit_binding = 0;
  s1.energy_consumed_wh = 4.005; /* 4.00499999... in binary */
  s1.total_consumed_wh = 46.592;
  s1.time_stopped_s = 2.5;
  ok(aev_couple_out_sample(o, &s1, &err), &err);

  aev_couple_stranding ev = {7.5, ODD_ID, "stranded", "E,1", 12.25, 0.05};
  ok(aev_couple_out_stranding(o, &ev, &err), &err);

  aev_couple_vehicle_row r1 = {0};
  r1.id = "ev,1";
  r1.vehicle_file = "veh \"x\".xml";
  r1.type_id = "evType";
  r1.depart_s = 0.5;
  r1.arrival_s = 120.25;
  r1.distance_m = 1500.0;
  r1.energy_out_wh = 300.0;
  r1.energy_in_wh = 60.0;
  r1.regen_share = 0.2;
  r1.soc_start = 0.8;
  r1.soc_end = 0.7;
  r1.soc_min = 0.69;
  r1.time_limited_s = 5.0;
  r1.time_s = 119.75;
  aev_drive_metrics dm = {0};
  dm.mean_speed_mps = 12.5;
  dm.max_speed_mps = 20.25;
  dm.idle_share = 0.125;
  dm.stops_per_km = 1.5;
  dm.pke_mps2 = 0.375;
  dm.rpa_mps2 = 0.1875;
  r1.drive = &dm;
  r1.teleports = 2;
  r1.speed_first_mps = 13.89;
  r1.speed_last_mps = -1e-9; /* rounds to zero: printed 0.0000, not -0.0000 */
  ok(aev_couple_out_vehicle(o, &r1, &err), &err);

  aev_couple_vehicle_row r2 = {0};
  r2.id = ODD_ID;
  r2.vehicle_file = "v.xml";
  r2.type_id = NULL;
  r2.depart_s = 3.0;
  r2.arrival_s = NAN;
  r2.distance_m = 0.5;
  r2.energy_out_wh = 0.25;
  r2.regen_share = NAN;
  r2.soc_start = 0.5;
  r2.soc_end = 0.49;
  r2.soc_min = 0.49;
  r2.time_s = 10.0;
  r2.stranded = 1;
  ok(aev_couple_out_vehicle(o, &r2, &err), &err);

  /* removed by SUMO at 7 s: that time, but not completed */
  aev_couple_vehicle_row r3 = r2;
  r3.id = "gone";
  r3.arrival_s = 7.0;
  r3.stranded = 0;
  r3.removed = 1;
  ok(aev_couple_out_vehicle(o, &r3, &err), &err);

  ok(aev_couple_out_timestep(o, 3.0, &err), &err); /* no samples */
  close_ok(&o);

  char *trace = slurp(dir, "soc-trace.csv");
  assert_text(trace,
              "time_s,id,speed_mps,accel_mps2,grade,motor_torque_nm,"
              "motor_speed_radps,battery_current_a,battery_voltage_v,"
              "battery_power_w,soc,accel_limit_mps2,decel_limit_mps2,"
              "limit_binding,limits\n"
              "1.000,\"ev,1\",11.5478,0.4600,0.0100,120.500,400.250,50.125,"
              "350.500,17568.3,0.5000000,2.5000,4.5000,1,torque|soc\n"
              "1.000,\"a&\"\"b'<>\",0.0000,-0.2500,0.0000,-10.250,0.000,"
              "-5.500,360.000,-1980.0,0.4900000,2.5000,4.5000,0,\n"
              "2.000,\"ev,1\",12.0000,0.5000,0.0100,120.500,400.250,50.125,"
              "350.500,17568.3,0.5000000,2.5000,4.5000,0,battery_power\n");
  free(trace);

  char *veh = slurp(dir, "vehicles.csv");
  assert_text(veh,
              "id,vehicle_file,type,depart_s,arrival_s,distance_m,"
              "energy_out_wh,energy_in_wh,net_wh,wh_per_km,regen_share,"
              "soc_start,soc_end,soc_min,time_equipped_s,time_limited_s,"
              "stranded,completed,mean_speed_mps,max_speed_mps,idle_share,"
              "stops_per_km,pke_mps2,rpa_mps2,teleports,sumo_values_rejected,"
              "speed_first_mps,speed_last_mps,removed\n"
              "\"ev,1\",\"veh \"\"x\"\".xml\",evType,0.500,120.250,1500.000,"
              "300.000,60.000,240.000,160.000,0.2000,0.8000000,0.7000000,"
              "0.6900000,119.750,5.000,0,1,12.5000,20.2500,0.12500,1.5000,"
              "0.37500,0.18750,2,0,13.8900,0.0000,0\n"
              "\"a&\"\"b'<>\",v.xml,,3.000,,0.500,0.250,0.000,0.250,,,"
              "0.5000000,0.4900000,0.4900000,10.000,0.000,1,0,,,,,,,0,0,0.0000,"
              "0.0000,0\n"
              "gone,v.xml,,3.000,7.000,0.500,0.250,0.000,0.250,,,"
              "0.5000000,0.4900000,0.4900000,10.000,0.000,0,0,,,,,,,0,0,0.0000,"
              "0.0000,1\n");
  free(veh);

  char *strand = slurp(dir, "strandings.csv");
  assert_text(strand,
              "time_s,id,event,edge,pos_m,soc\n"
              "7.500,\"a&\"\"b'<>\",stranded,\"E,1\",12.250,0.0500000\n");
  free(strand);

  char *raw = slurp(dir, "battery.xml");
  assert_contains(raw, "<vehicle id=\"a&amp;&quot;b&apos;&lt;&gt;\" ");
  assert_contains(raw, " lane=\"l&amp;&quot;1\" ");
  assert_contains(raw, "generated by aevsim");
  free(raw);

  xmlDoc *doc = parse_battery(dir);
  xmlNode *root = xmlDocGetRootElement(doc);
  xmlNode *ts[4], *v[4];
  assert_int_equal(children(root, "timestep", ts, 4), 2); /* 0, 3: empty */
  assert_attr(ts[0], "time", "1.00");
  assert_attr(ts[1], "time", "2.00");

  assert_int_equal(children(ts[0], "vehicle", v, 4), 2);
  static const char *const sumo_attrs[] = {"id",
                                           "energyConsumed",
                                           "totalEnergyConsumed",
                                           "totalEnergyRegenerated",
                                           "actualBatteryCapacity",
                                           "maximumBatteryCapacity",
                                           "chargingStationId",
                                           "energyCharged",
                                           "energyChargedInTransit",
                                           "energyChargedStopped",
                                           "speed",
                                           "acceleration",
                                           "x",
                                           "y",
                                           "lane",
                                           "posOnLane",
                                           "timeStopped"};
  int i = 0;
  for (xmlAttr *a = v[0]->properties; a; a = a->next, i++) {
    assert_true(i < 17);
    assert_string_equal((const char *)a->name, sumo_attrs[i]);
  }
  assert_int_equal(i, 17);
  assert_attr(v[0], "id", "ev,1");
  assert_attr(v[0], "energyConsumed", "3.55");
  assert_attr(v[0], "actualBatteryCapacity", "17458.43");
  assert_attr(v[0], "speed", "11.55");
  assert_attr(v[1], "id", ODD_ID);
  assert_attr(v[1], "lane", "l&\"1");
  assert_attr(v[1], "energyConsumed", "-0.55");
  assert_attr(v[1], "acceleration", "-0.25");
  assert_attr(v[1], "timeStopped", "1"); /* 10 x 0.1 s */

  assert_int_equal(children(ts[1], "vehicle", v, 4), 1);
  assert_attr(v[0], "id", "ev,1");
  assert_attr(v[0], "energyConsumed", "4.00");
  assert_attr(v[0], "totalEnergyConsumed", "46.59");
  assert_attr(v[0], "speed", "12.00");
  assert_attr(v[0], "timeStopped", "2");
  xmlFreeDoc(doc);

  remove_outputs(dir);
  rmdir(mid);
  rmdir(base);
}

/* An id far longer than the row buffer, with characters to escape. */
static void test_long_id(void **state) {
  (void)state;
  char dir[512];
  tmp_dir(dir, sizeof dir, "long");
  size_t n = 5000;
  char *id = malloc(n + 1);
  assert_non_null(id);
  for (size_t k = 0; k < n; k++)
    id[k] = "x\"&,"[k % 4];
  id[n] = '\0';

  aev_couple_out *o = open_ok(dir);
  aev_error err = {0};
  aev_couple_sample s = sample_9();
  s.id = id;
  ok(aev_couple_out_timestep(o, 1.0, &err), &err);
  ok(aev_couple_out_sample(o, &s, &err), &err);
  aev_couple_stranding ev = {1.0, id, "limp", "e", 0.0, 0.1};
  ok(aev_couple_out_stranding(o, &ev, &err), &err);
  close_ok(&o);

  char *trace = slurp(dir, "soc-trace.csv");
  const char *row = strchr(trace, '\n') + 1;
  assert_int_equal(strncmp(row, "10.000,\"", 8), 0);
  const char *p = row + 8;
  for (size_t k = 0; k < n; k++) {
    if (id[k] == '"') {
      assert_int_equal(p[0], '"');
      p++;
    }
    assert_int_equal(*p, id[k]);
    p++;
  }
  assert_int_equal(strncmp(p, "\",11.5478,", 10), 0);
  free(trace);

  xmlDoc *doc = parse_battery(dir);
  xmlNode *ts[2], *v[2];
  assert_int_equal(children(xmlDocGetRootElement(doc), "timestep", ts, 2), 1);
  assert_int_equal(children(ts[0], "vehicle", v, 2), 1);
  xmlChar *got = xmlGetProp(v[0], (const xmlChar *)"id");
  assert_non_null(got);
  assert_string_equal((const char *)got, id);
  xmlFree(got);
  xmlFreeDoc(doc);
  free(id);
  remove_outputs(dir);
}

/* ---- empty and cut-short runs ---- */

static void test_empty_run(void **state) {
  (void)state;
  char dir[512];
  tmp_dir(dir, sizeof dir, "empty");
  aev_couple_out *o = open_ok(dir);
  close_ok(&o);

  xmlDoc *doc = parse_battery(dir);
  assert_null(xmlFirstElementChild(xmlDocGetRootElement(doc)));
  xmlFreeDoc(doc);
  char *text = slurp(dir, "strandings.csv");
  assert_text(text, "time_s,id,event,edge,pos_m,soc\n");
  free(text);
  text = slurp(dir, "vehicles.csv");
  assert_int_equal(strchr(text, '\n')[1], '\0'); /* the header only */
  free(text);

  /* timesteps without samples write nothing either */
  o = open_ok(dir);
  aev_error err = {0};
  for (int k = 0; k < 3; k++)
    ok(aev_couple_out_timestep(o, k, &err), &err);
  close_ok(&o);
  doc = parse_battery(dir);
  assert_null(xmlFirstElementChild(xmlDocGetRootElement(doc)));
  xmlFreeDoc(doc);
  remove_outputs(dir);
}

static void test_close_mid_timestep(void **state) {
  (void)state;
  char dir[512];
  tmp_dir(dir, sizeof dir, "early");
  aev_couple_out *o = open_ok(dir);
  aev_error err = {0};
  aev_couple_sample s = sample_9();
  ok(aev_couple_out_timestep(o, 10.0, &err), &err);
  ok(aev_couple_out_sample(o, &s, &err), &err);
  ok(aev_couple_out_timestep(o, 11.0, &err), &err);
  s.time_s = 11.0;
  ok(aev_couple_out_sample(o, &s, &err), &err);
  close_ok(&o); /* inside the 11 s timestep */

  xmlDoc *doc = parse_battery(dir);
  xmlNode *ts[3], *v[2];
  assert_int_equal(children(xmlDocGetRootElement(doc), "timestep", ts, 3), 2);
  assert_attr(ts[1], "time", "11.00");
  assert_int_equal(children(ts[1], "vehicle", v, 2), 1);
  xmlFreeDoc(doc);
  remove_outputs(dir);
}

/* A run that stops: run.json says "running" from the start, then
 * "incomplete" with the reason; battery.xml stays well-formed with a
 * comment saying so; a step that failed half-way is cut from the traces
 * (vehicles.csv keeps its rows). */
static void test_incomplete_run_is_marked(void **state) {
  (void)state;
  char dir[512];
  tmp_dir(dir, sizeof dir, "incomplete");
  aev_couple_out *o = open_one_step(dir);
  char *run = slurp(dir, "run.json");
  assert_non_null(strstr(run, "\"status\": \"running\""));
  free(run);
  aev_error err = {0};
  aev_couple_sample s = sample_9();
  char *before = slurp(dir, "soc-trace.csv");
  /* the 11 s step fails half-way, after one sample and one vehicle row */
  ok(aev_couple_out_timestep(o, 11.0, &err), &err);
  s.time_s = 11.0;
  ok(aev_couple_out_sample(o, &s, &err), &err);
  aev_couple_vehicle_row r;
  memset(&r, 0, sizeof r);
  r.id = "gone";
  r.vehicle_file = "v.xml";
  r.type_id = "t";
  r.arrival_s = 11.0;
  ok(aev_couple_out_vehicle(o, &r, &err), &err);
  aev_couple_out_set_end(o, 0, "SUMO died -- \"badly\"", 10.0, 11, 1);
  ok(aev_couple_out_close(&o, &err), &err);

  char *after = slurp(dir, "soc-trace.csv");
  assert_string_equal(after, before); /* the 11 s sample is gone */
  free(before);
  free(after);
  xmlDoc *doc = parse_battery(dir); /* still well-formed */
  xmlNode *ts[3];
  assert_int_equal(children(xmlDocGetRootElement(doc), "timestep", ts, 3), 1);
  assert_attr(ts[0], "time", "10.00");
  xmlFreeDoc(doc);
  char *xml = slurp(dir, "battery.xml");
  assert_non_null(strstr(xml, "<!-- aevsim: INCOMPLETE run: SUMO died -  "
                              "\"badly\". The samples end at the last "
                              "finished step (t = 10.00 s)"));
  free(xml);
  char *veh = slurp(dir, "vehicles.csv");
  assert_non_null(strstr(veh, "\ngone,v.xml,t,"));
  free(veh);
  run = slurp(dir, "run.json");
  assert_non_null(strstr(run, "\"status\": \"incomplete\""));
  assert_non_null(strstr(run, "\"last_step_s\": 10.000"));
  assert_non_null(strstr(run, "\"steps\": 11"));
  assert_non_null(strstr(run, "\"reason\": \"SUMO died -- \\\"badly\\\"\""));
  free(run);
  remove_outputs(dir);
}

/* A reason that ends a sentence of its own, as SUMO's messages do, gets no
 * second period in battery.xml's comment; one that does not gets one;
 * run.json keeps the reason as it is. */
static void test_incomplete_reason_period(void **state) {
  (void)state;
  char dir[512];
  tmp_dir(dir, sizeof dir, "period");
  const char *reasons[] = {
      "SUMO (libsumo) failed in the step after t = 4.0 s: The edge 'x' "
      "within the route for vehicle 'bad' is not known.  The route can not "
      "be build.",
      "stopped, really? ", "interrupted at t = 4.00 s (after 5 steps)"};
  const char *want[] = {"can not be build. The samples end at",
                        "stopped, really?  The samples end at",
                        "(after 5 steps). The samples end at"};
  /* (parenthesised: one element split for width, not a missing comma) */
  const char *json[] = {("\"reason\": \"SUMO (libsumo) failed in the step "
                         "after t = 4.0 s: The edge 'x' within the route for "
                         "vehicle 'bad' is not known.  The route can not be "
                         "build.\","),
                        "\"reason\": \"stopped, really? \",",
                        ("\"reason\": \"interrupted at t = 4.00 s (after 5 "
                         "steps)\",")};
  for (int i = 0; i < 3; i++) {
    aev_couple_out *o = open_ok(dir);
    aev_error err = {0};
    aev_couple_out_set_end(o, 0, reasons[i], 4.0, 5, 0);
    ok(aev_couple_out_close(&o, &err), &err);
    char *xml = slurp(dir, "battery.xml");
    assert_non_null(strstr(xml, want[i]));
    assert_null(strstr(xml, ".."));
    free(xml);
    char *run = slurp(dir, "run.json");
    assert_non_null(strstr(run, json[i]));
    free(run);
  }
  remove_outputs(dir);
}

/* run.json says how the run was made: scenario, backend, vehicle files,
 * overrides and the working directory the relative paths are relative to,
 * from "running" on and still after the end; text is escaped, a run with a
 * connected SUMO has no sumocfg, and a working directory that cannot be
 * read (removed) is null. */
static void test_run_json_describes_the_run(void **state) {
  (void)state;
  char dir[512], cwd[1024], want[2048];
  tmp_dir(dir, sizeof dir, "runinfo");
  assert_non_null(getcwd(cwd, sizeof cwd));
  assert_int_equal(cwd[0], '/');
  aev_couple_out *o = open_ok(dir);
  aev_error err = {0};
  const char *files[] = {"vehicles/paper-aev.xml", "odd \"name\".xml"};
  const char *sets[] = {"battery.capacity_ah=100", "body.mass_kg=1800"};
  aev_couple_run_info info = {"s/grid.sumocfg", "libsumo", files, 2, sets, 2};
  ok(aev_couple_out_describe(o, &info, &err), &err);
  snprintf(want, sizeof want,
           "\"run\": {\"sumocfg\": \"s/grid.sumocfg\", \"backend\": "
           "\"libsumo\", \"vehicle_files\": [\"vehicles/paper-aev.xml\", "
           "\"odd \\\"name\\\".xml\"], \"sets\": [\"battery.capacity_ah=100\", "
           "\"body.mass_kg=1800\"], \"cwd\": \"%s\"},",
           cwd);
  char *run = slurp(dir, "run.json");
  assert_non_null(strstr(run, "\"status\": \"running\""));
  assert_non_null(strstr(run, want));
  free(run);
  close_ok(&o);
  run = slurp(dir, "run.json");
  assert_non_null(strstr(run, "\"status\": \"complete\""));
  assert_non_null(strstr(run, want));
  free(run);
  o = open_ok(dir);
  aev_couple_run_info remote = {NULL, "traci", files, 1, NULL, 0};
  ok(aev_couple_out_describe(o, &remote, &err), &err);
  close_ok(&o);
  run = slurp(dir, "run.json");
  snprintf(want, sizeof want,
           "\"run\": {\"sumocfg\": null, \"backend\": \"traci\", "
           "\"vehicle_files\": [\"vehicles/paper-aev.xml\"], \"sets\": [], "
           "\"cwd\": \"%s\"},",
           cwd);
  assert_non_null(strstr(run, want));
  free(run);
  /* run from a folder that was removed meanwhile: no cwd to name */
  char gone[600];
  snprintf(gone, sizeof gone, "%s-gone", dir);
  rmdir(gone); /* left by an earlier run that failed here */
  assert_int_equal(mkdir(gone, 0777), 0);
  assert_int_equal(chdir(gone), 0);
  assert_int_equal(rmdir(gone), 0);
  o = open_ok(dir);
  ok(aev_couple_out_describe(o, &remote, &err), &err);
  close_ok(&o);
  assert_int_equal(chdir(cwd), 0);
  run = slurp(dir, "run.json");
  assert_non_null(strstr(run, "\"sets\": [], \"cwd\": null},"));
  free(run);
  /* a path that is not UTF-8 (JSON must be): its bad byte becomes U+FFFD,
   * the valid sequences around it stay as they are */
  o = open_ok(dir);
  const char *latin[] = {"v\xe9hicule-\xc3\xa9.xml"};
  aev_couple_run_info odd = {"s/\xff.sumocfg", "libsumo", latin, 1, NULL, 0};
  ok(aev_couple_out_describe(o, &odd, &err), &err);
  close_ok(&o);
  run = slurp(dir, "run.json");
  assert_non_null(strstr(run, "\"sumocfg\": \"s/\\ufffd.sumocfg\""));
  assert_non_null(strstr(run, "[\"v\\ufffdhicule-\xc3\xa9.xml\"]"));
  free(run);
  remove_outputs(dir);
}

/* Closing without saying how the run ended marks it incomplete; a run
 * that ended says "complete". */
static void test_run_json_complete(void **state) {
  (void)state;
  char dir[512];
  tmp_dir(dir, sizeof dir, "runjson");
  aev_couple_out *o = open_ok(dir);
  aev_error err = {0};
  ok(aev_couple_out_close(&o, &err), &err);
  char *run = slurp(dir, "run.json");
  assert_non_null(strstr(run, "\"status\": \"incomplete\""));
  assert_non_null(strstr(run, "did not say how it ended"));
  free(run);
  o = open_ok(dir);
  close_ok(&o);
  run = slurp(dir, "run.json");
  assert_non_null(strstr(run, "\"status\": \"complete\""));
  free(run);
  char *xml = slurp(dir, "battery.xml");
  assert_null(strstr(xml, "INCOMPLETE"));
  free(xml);
  remove_outputs(dir);
}

/* ---- errors ---- */

static void test_outdir_is_a_file(void **state) {
  (void)state;
  char path[512], sub[600];
  tmp_dir(path, sizeof path, "is_a_file");
  FILE *fp = fopen(path, "w");
  assert_non_null(fp);
  fclose(fp);

  static char sentinel;
  aev_couple_out *o = (aev_couple_out *)(void *)&sentinel; /* to be nulled */
  aev_error err = {0};
  assert_int_equal(aev_couple_out_open(path, &o, &err), AEV_ERR_IO);
  assert_null(o);
  assert_int_equal(err.status, AEV_ERR_IO);
  assert_contains(err.message, path);
  assert_contains(err.message, "not a directory");

  /* a parent that is a file */
  snprintf(sub, sizeof sub, "%s/sub/dir", path);
  memset(&err, 0, sizeof err);
  assert_int_equal(aev_couple_out_open(sub, &o, &err), AEV_ERR_IO);
  assert_null(o);
  assert_contains(err.message, path);
  remove(path);
}

/* soc-trace.csv is a link to /dev/full: the first flush fails, every later
 * call returns that error without writing, close reports it too, and
 * battery.xml still ends properly. */
static void test_write_error_is_sticky(void **state) {
  (void)state;
  char dir[512], link[700];
  tmp_dir(dir, sizeof dir, "full");
  mkdir(dir, 0777);
  file_in(link, sizeof link, dir, "soc-trace.csv");
  unlink(link);
  if (symlink("/dev/full", link) != 0) {
    print_message("cannot link to /dev/full: test skipped\n");
    skip();
  }

  aev_couple_out *o = open_ok(dir);
  aev_error err = {0};
  aev_couple_sample s = sample_9();
  assert_int_equal(aev_couple_out_timestep(o, 10.0, &err), AEV_ERR_IO);
  assert_contains(err.message, link);
  assert_contains(err.message, strerror(ENOSPC));

  aev_error later = {0};
  assert_int_equal(aev_couple_out_sample(o, &s, &later), AEV_ERR_IO);
  assert_string_equal(later.message, err.message);
  aev_couple_stranding ev = {1.0, "9", "stranded", "e", 0.0, 0.0};
  memset(&later, 0, sizeof later);
  assert_int_equal(aev_couple_out_stranding(o, &ev, &later), AEV_ERR_IO);
  assert_string_equal(later.message, err.message);
  aev_couple_vehicle_row r = {0};
  r.id = "9";
  assert_int_equal(aev_couple_out_vehicle(o, &r, NULL), AEV_ERR_IO);
  assert_int_equal(aev_couple_out_timestep(o, 11.0, NULL), AEV_ERR_IO);
  memset(&later, 0, sizeof later);
  assert_int_equal(aev_couple_out_close(&o, &later), AEV_ERR_IO);
  assert_null(o);
  assert_string_equal(later.message, err.message);

  xmlDoc *doc = parse_battery(dir);
  assert_null(xmlFirstElementChild(xmlDocGetRootElement(doc)));
  xmlFreeDoc(doc);
  char *text = slurp(dir, "vehicles.csv"); /* the row was not written */
  assert_int_equal(strchr(text, '\n')[1], '\0');
  free(text);
  remove_outputs(dir);
}

/* A write that fails part-way (a full disk; here a file-size limit) leaves
 * part of a row on disk and in the stream. Closing cuts every failed file
 * back to the last mark and still closes battery.xml: the outputs end on a
 * whole row and parse, and the error is reported. (Review found
 * battery.xml left unclosed with half an element.) The limit is lifted
 * before closing, as cutting a file back gives its space back on a full
 * disk. */
static void test_write_failure_cut_back(void **state) {
  (void)state;
  char dir[512];
  tmp_dir(dir, sizeof dir, "efbig");
  aev_couple_out *o = open_one_step(dir);
  aev_error err = {0};
  aev_couple_sample s = sample_9();
  char *trace_before = slurp(dir, "soc-trace.csv");
  char *xml_before = slurp(dir, "battery.xml");
  size_t biggest = strlen(trace_before) > strlen(xml_before)
                       ? strlen(trace_before)
                       : strlen(xml_before);

  struct rlimit old_lim, lim;
  assert_int_equal(getrlimit(RLIMIT_FSIZE, &old_lim), 0);
  lim = old_lim;
  lim.rlim_cur = (rlim_t)(biggest + 1000);
  void (*old_sig)(int) = signal(SIGXFSZ, SIG_IGN);
  assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
  aev_status st = aev_couple_out_timestep(o, 11.0, &err);
  s.time_s = 11.0;
  for (int i = 0; st == AEV_OK && i < 1000; i++) {
    st = aev_couple_out_sample(o, &s, &err);
    if (st == AEV_OK && i % 50 == 49) st = aev_couple_out_mark(o, &err);
  }
  assert_int_equal(setrlimit(RLIMIT_FSIZE, &old_lim), 0);
  signal(SIGXFSZ, old_sig);
  assert_int_equal(st, AEV_ERR_IO);
  assert_contains(err.message, strerror(EFBIG));

  aev_couple_out_set_end(o, 0, err.message, 10.0, 11, 1);
  aev_error cerr = {0};
  assert_int_equal(aev_couple_out_close(&o, &cerr), AEV_ERR_IO);
  assert_string_equal(cerr.message, err.message);

  /* every file ends on a whole row; battery.xml parses and is closed */
  const char *names[] = {"soc-trace.csv", "battery.xml", "vehicles.csv"};
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
    char *text = slurp(dir, names[i]);
    size_t n = strlen(text);
    assert_true(n > 0 && text[n - 1] == '\n');
    free(text);
  }
  xmlDoc *doc = parse_battery(dir);
  xmlNode *ts[2];
  int n_ts = children(xmlDocGetRootElement(doc), "timestep", ts, 2);
  assert_true(n_ts >= 1);
  assert_attr(ts[0], "time", "10.00");
  xmlFreeDoc(doc);
  char *xml = slurp(dir, "battery.xml");
  assert_non_null(strstr(xml, "<!-- aevsim: INCOMPLETE run: "));
  assert_non_null(strstr(xml, "</battery-export>\n"));
  free(xml);
  /* the trace keeps whole rows of the marks, nothing of the failed part */
  char *trace = slurp(dir, "soc-trace.csv");
  assert_true(strncmp(trace, trace_before, strlen(trace_before)) == 0);
  free(trace);
  char *run = slurp(dir, "run.json");
  assert_non_null(strstr(run, "\"status\": \"incomplete\""));
  free(run);
  free(trace_before);
  free(xml_before);
  remove_outputs(dir);
}

static void test_misuse(void **state) {
  (void)state;
  char dir[512];
  tmp_dir(dir, sizeof dir, "misuse");
  aev_error err = {0};
  aev_couple_out *o = NULL;
  assert_int_equal(aev_couple_out_open(NULL, &o, &err), AEV_ERR_ARGUMENT);
  assert_int_equal(aev_couple_out_open("", &o, &err), AEV_ERR_ARGUMENT);
  assert_int_equal(aev_couple_out_open(dir, NULL, &err), AEV_ERR_ARGUMENT);
  assert_null(o);

  aev_couple_sample s = sample_9();
  assert_int_equal(aev_couple_out_timestep(NULL, 0.0, &err), AEV_ERR_ARGUMENT);
  assert_int_equal(aev_couple_out_sample(NULL, &s, &err), AEV_ERR_ARGUMENT);

  /* a sample before any timestep is refused, and is not a sticky error */
  o = open_ok(dir);
  assert_int_equal(aev_couple_out_sample(o, &s, &err), AEV_ERR_ARGUMENT);
  assert_contains(err.message, "aev_couple_out_timestep");
  assert_int_equal(aev_couple_out_sample(o, NULL, &err), AEV_ERR_ARGUMENT);
  s.id = NULL;
  assert_int_equal(aev_couple_out_sample(o, &s, &err), AEV_ERR_ARGUMENT);
  assert_int_equal(aev_couple_out_vehicle(o, NULL, &err), AEV_ERR_ARGUMENT);
  assert_int_equal(aev_couple_out_stranding(o, NULL, &err), AEV_ERR_ARGUMENT);
  s = sample_9();
  ok(aev_couple_out_timestep(o, 10.0, &err), &err);
  ok(aev_couple_out_sample(o, &s, &err), &err);
  close_ok(&o);
  remove_outputs(dir);
}

static void test_close_null(void **state) {
  (void)state;
  aev_couple_out *o = NULL;
  assert_int_equal(aev_couple_out_close(NULL, NULL), AEV_OK);
  assert_int_equal(aev_couple_out_close(&o, NULL), AEV_OK);
  assert_null(o);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_battery_xml_is_sumo_layout),
      cmocka_unit_test(test_run_files),
      cmocka_unit_test(test_long_id),
      cmocka_unit_test(test_empty_run),
      cmocka_unit_test(test_close_mid_timestep),
      cmocka_unit_test(test_outdir_is_a_file),
      cmocka_unit_test(test_write_error_is_sticky),
      cmocka_unit_test(test_write_failure_cut_back),
      cmocka_unit_test(test_misuse),
      cmocka_unit_test(test_close_null),
      cmocka_unit_test(test_incomplete_run_is_marked),
      cmocka_unit_test(test_incomplete_reason_period),
      cmocka_unit_test(test_run_json_complete),
      cmocka_unit_test(test_run_json_describes_the_run),
  };
  int failed = cmocka_run_group_tests(tests, NULL, NULL);
  xmlCleanupParser();
  return failed;
}
