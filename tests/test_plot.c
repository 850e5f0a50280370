/* test_plot.c - the figure writer (aev/plot.h): every panel kind to PNG and
 * SVG at the asked size, many figures in one process, auto ranges on
 * awkward data, and one check per argument and I/O error. */
#define _POSIX_C_SOURCE 200809L

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h> /* after the four above, which it needs */

#include "test_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "aev/plot.h"

#define N_POINTS 200
#define NX 24
#define NY 16
#define N_BINS 12

/* ---- helpers ---- */

static void tmp_path(char *buf, size_t size, const char *name) {
  snprintf(buf, size, "%s/test_plot_%s", AEV_TEST_TMPDIR, name);
}

static long file_size(const char *path) {
  struct stat sb;
  return stat(path, &sb) == 0 ? (long)sb.st_size : -1;
}

/* The first size bytes of path; the caller frees. */
static unsigned char *head(const char *path, size_t size) {
  unsigned char *buf = calloc(1, size + 1);
  FILE *fp = fopen(path, "rb");
  assert_non_null(buf);
  if (!fp) {
    print_error("%s: cannot open\n", path);
    fail();
  }
  size_t got = fread(buf, 1, size, fp);
  fclose(fp);
  assert_true(got > 0);
  return buf;
}

static uint32_t be32(const unsigned char *p) {
  return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 |
         (uint32_t)p[3];
}

/* A PNG whose IHDR says width x height. */
static void assert_png(const char *path, int width, int height) {
  static const unsigned char sig[8] = {0x89, 'P',  'N',  'G',
                                       '\r', '\n', 0x1a, '\n'};
  unsigned char *b = head(path, 24);
  assert_memory_equal(b, sig, 8);
  assert_memory_equal(b + 12, "IHDR", 4);
  assert_int_equal(be32(b + 16), width);
  assert_int_equal(be32(b + 20), height);
  free(b);
}

/* An SVG document whose root is width x height points. */
static void assert_svg(const char *path, int width, int height) {
  char want[96];
  char *b = (char *)head(path, 2048);
  assert_contains(b, "<?xml");
  assert_contains(b, "<svg");
  snprintf(want, sizeof want, "width=\"%dpt\" height=\"%dpt\"", width, height);
  assert_contains(b, want);
  free(b);
}

/* ---- data shared by the figures ---- */

typedef struct {
  double t[N_POINTS], speed[N_POINTS], target[N_POINTS], soc[N_POINTS];
  double edges[N_BINS + 1], counts[N_BINS];
  double density[NX * NY];
  aev_plot_series xy[3];
  aev_plot_vline vlines[3];
  aev_plot_panel panels[3];
} sample;

static void sample_init(sample *s) {
  memset(s, 0, sizeof *s);
  for (int i = 0; i < N_POINTS; i++) {
    s->t[i] = i;
    s->target[i] = 10.0 + 8.0 * sin(i / 15.0);
    s->speed[i] = s->target[i] - 1.0;
    s->soc[i] = 0.9 - 0.0005 * i;
  }
  s->speed[50] = NAN; /* splits the line */
  s->soc[70] = INFINITY;
  for (int i = 0; i <= N_BINS; i++)
    s->edges[i] = 0.5 + 0.05 * i;
  for (int i = 0; i < N_BINS; i++)
    s->counts[i] = (double)(i * (N_BINS - i));
  for (int ix = 0; ix < NX; ix++)
    for (int iy = 0; iy < NY; iy++)
      s->density[ix * NY + iy] = (ix + iy) % 5 == 0 ? 0.0 : ix * iy;
  s->xy[0] = (aev_plot_series){s->t,     s->target,       N_POINTS,
                               "target", AEV_PLOT_DASHED, 1};
  s->xy[1] =
      (aev_plot_series){s->t, s->speed, N_POINTS, "speed", AEV_PLOT_LINE, 0};
  s->xy[2] =
      (aev_plot_series){s->t, s->soc, N_POINTS, "soc # 1", AEV_PLOT_POINTS, 9};
  s->vlines[0] = (aev_plot_vline){40.0, "stop", 3};
  s->vlines[1] = (aev_plot_vline){45.0, "limp mode", 4};
  s->vlines[2] = (aev_plot_vline){0.71, "mean 0.71", 3};
  s->panels[0] = (aev_plot_panel){.kind = AEV_PANEL_XY,
                                  .title = "Tracking",
                                  .xlabel = "time (s)",
                                  .ylabel = "speed (m/s)",
                                  .xmin = 0.0, /* min >= max: auto */
                                  .xmax = 0.0,
                                  .series = s->xy,
                                  .n_series = 3,
                                  .vlines = s->vlines,
                                  .n_vlines = 2};
  s->panels[1] = (aev_plot_panel){.kind = AEV_PANEL_HIST,
                                  .title = "Final SoC",
                                  .xlabel = "soc",
                                  .ylabel = "vehicles",
                                  .edges = s->edges,
                                  .counts = s->counts,
                                  .n_bins = N_BINS,
                                  .vlines = s->vlines + 2,
                                  .n_vlines = 1};
  s->panels[2] = (aev_plot_panel){.kind = AEV_PANEL_DENSITY,
                                  .title = "Operating points",
                                  .xlabel = "motor speed (rad/s)",
                                  .ylabel = "torque (N·m)",
                                  .xmin = 0.0,
                                  .xmax = 1200.0,
                                  .ymin = -300.0,
                                  .ymax = 300.0,
                                  .values = s->density,
                                  .nx = NX,
                                  .ny = NY,
                                  .zlabel = "steps"};
}

/* Writes f to stem.png and stem.svg and checks both. */
static void write_and_check(const aev_plot_figure *f, const char *name) {
  char stem[512], png[520], svg[520];
  aev_error err = {AEV_OK, ""};
  tmp_path(stem, sizeof stem, name);
  snprintf(png, sizeof png, "%s.png", stem);
  snprintf(svg, sizeof svg, "%s.svg", stem);
  remove(png);
  remove(svg);
  aev_status st = aev_plot_write_both(f, stem, &err);
  if (st != AEV_OK) print_error("%s: %s\n", name, err.message);
  assert_int_equal(st, AEV_OK);
  assert_png(png, f->width_px, f->height_px);
  assert_svg(svg, f->width_px, f->height_px);
}

/* ---- figures ---- */

static void test_every_panel_kind(void **state) {
  (void)state;
  sample *s = malloc(sizeof *s);
  assert_non_null(s);
  sample_init(s);
  static const char *const names[] = {"xy", "hist", "density"};
  for (int i = 0; i < 3; i++) {
    aev_plot_figure f = {names[i], &s->panels[i], 1, 1000, 600};
    write_and_check(&f, names[i]);
  }
  aev_plot_figure all = {"All three", s->panels, 3, 900, 1300};
  write_and_check(&all, "stacked");
  free(s);
}

static void test_many_figures_in_a_row(void **state) {
  (void)state;
  sample *s = malloc(sizeof *s);
  char path[512];
  aev_error err = {AEV_OK, ""};
  assert_non_null(s);
  sample_init(s);
  tmp_path(path, sizeof path, "again.png");
  /* More than PLplot's 100 streams: each figure must give its own back. */
  for (int i = 0; i < 120; i++) {
    aev_plot_figure f = {NULL, &s->panels[i % 3], 1, 300 + i, 200};
    assert_int_equal(aev_plot_write(&f, path, &err), AEV_OK);
  }
  assert_png(path, 300 + 119, 200);
  free(s);
}

static void test_awkward_data(void **state) {
  (void)state;
  double x[4] = {1.0, 1.0, 1.0, 1.0}, y[4] = {5.0, 5.0, 5.0, 5.0};
  double nan_y[4] = {NAN, 2.0, NAN, NAN};
  double zero[4] = {0.0, 0.0, 0.0, 0.0}, edges[5] = {0, 1, 2, 3, 4};
  double cells[4] = {0.0, 0.0, 0.0, 0.0};
  aev_plot_series flat[2] = {{x, y, 4, "flat", AEV_PLOT_LINE, 0},
                             {x, nan_y, 4, "one point", AEV_PLOT_LINE, -3}};
  aev_plot_panel p[3] = {
      {.kind = AEV_PANEL_XY, .series = flat, .n_series = 2},
      {.kind = AEV_PANEL_HIST, .edges = edges, .counts = zero, .n_bins = 4},
      {.kind = AEV_PANEL_DENSITY,
       .xmin = 0,
       .xmax = 1,
       .ymin = 0,
       .ymax = 1,
       .values = cells,
       .nx = 2,
       .ny = 2}};
  aev_plot_figure f = {NULL, p, 3, 400, 700};
  write_and_check(&f, "awkward");
}

/* ---- errors ---- */

static void expect_error(const aev_plot_figure *f, const char *path,
                         aev_status want, const char *text) {
  aev_error err = {AEV_OK, ""};
  assert_int_equal(aev_plot_write(f, path, &err), want);
  assert_int_equal(err.status, want);
  assert_contains(err.message, text);
}

static void test_argument_errors(void **state) {
  (void)state;
  sample *s = malloc(sizeof *s);
  char path[512], pdf[512];
  assert_non_null(s);
  sample_init(s);
  tmp_path(path, sizeof path, "error.png");
  tmp_path(pdf, sizeof pdf, "figure.pdf");
  aev_plot_figure f = {NULL, s->panels, 1, 800, 500};

  remove(pdf);
  expect_error(&f, pdf, AEV_ERR_ARGUMENT, ".png or .svg");
  assert_int_equal(file_size(pdf), -1); /* nothing written */
  expect_error(&f, "noext", AEV_ERR_ARGUMENT, "unknown figure format");
  expect_error(NULL, path, AEV_ERR_ARGUMENT, "no figure");

  f.n_panels = 0;
  expect_error(&f, path, AEV_ERR_ARGUMENT, "1 to 8 panels");
  f.n_panels = 9;
  expect_error(&f, path, AEV_ERR_ARGUMENT, "1 to 8 panels");
  f.n_panels = 1;
  f.width_px = 10;
  expect_error(&f, path, AEV_ERR_ARGUMENT, "pixels");
  f.width_px = 800;

  double nan_y[2] = {NAN, NAN}, x[2] = {0, 1};
  aev_plot_series empty = {x, nan_y, 2, "empty", AEV_PLOT_LINE, 0};
  aev_plot_panel p = {.kind = AEV_PANEL_XY, .series = &empty, .n_series = 1};
  f.panels = &p;
  expect_error(&f, path, AEV_ERR_ARGUMENT, "no finite data");
  p.n_series = 0;
  expect_error(&f, path, AEV_ERR_ARGUMENT, "no series");

  aev_plot_panel d = s->panels[2];
  f.panels = &d;
  d.xmax = d.xmin;
  expect_error(&f, path, AEV_ERR_ARGUMENT, "ranges");
  d = s->panels[2];
  d.nx = 0;
  expect_error(&f, path, AEV_ERR_ARGUMENT, "nx, ny >= 1");

  aev_plot_panel h = s->panels[1];
  double bad_edges[3] = {0.0, 2.0, 1.0}, counts[2] = {1.0, 2.0};
  h.edges = bad_edges;
  h.counts = counts;
  h.n_bins = 2;
  f.panels = &h;
  expect_error(&f, path, AEV_ERR_ARGUMENT, "increasing");
  free(s);
}

static void test_io_error(void **state) {
  (void)state;
  sample *s = malloc(sizeof *s);
  char path[512];
  assert_non_null(s);
  sample_init(s);
  tmp_path(path, sizeof path, "no-such-dir/figure.png");
  aev_plot_figure f = {NULL, s->panels, 1, 800, 500};
  expect_error(&f, path, AEV_ERR_IO, path);
  expect_error(&f, path, AEV_ERR_IO, "No such file or directory");
  aev_error err = {AEV_OK, ""};
  assert_int_equal(aev_plot_write_both(&f, path, &err), AEV_ERR_IO);
  free(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_every_panel_kind),
      cmocka_unit_test(test_many_figures_in_a_row),
      cmocka_unit_test(test_awkward_data),
      cmocka_unit_test(test_argument_errors),
      cmocka_unit_test(test_io_error),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
