/* Drives the fuzzy-pi C ABI with recorded controller inputs and prints every output as the bits
 * of its doubles (hex), one line per call; tests/c_abi.rs computes the same lines with the Rust
 * crates and compares them. Usage: abi_test TRACE... (see crates/lab/tests/abi_traces.rs). */
#include "fuzzy_pi.h"

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_LINES 4096

static double c_in[MAX_LINES][6];
static double r_in[MAX_LINES][10];
static size_t n_c, n_r;

static void hex(double v) {
  uint64_t b;
  memcpy(&b, &v, sizeof b);
  printf(" %016" PRIx64, b);
}

static double unhex(const char *s) {
  uint64_t b = strtoull(s, NULL, 16);
  double v;
  memcpy(&v, &b, sizeof v);
  return v;
}

/* Every call is checked: an unexpected status ends the program with its name. */
static void ok(FpiStatus s, const char *what) {
  if (s != FPI_OK && s != FPI_NOT_READY) {
    fprintf(stderr, "%s: %s\n", what, fpi_status_name(s));
    exit(2);
  }
}

static int load(const char *path) {
  FILE *f = fopen(path, "r");
  char line[512];
  n_c = n_r = 0;
  if (!f) {
    fprintf(stderr, "%s: cannot open\n", path);
    return 0;
  }
  while (fgets(line, sizeof line, f)) {
    char *tok = strtok(line, " \n");
    double *row;
    int want, i;
    if (!tok) continue;
    if (strcmp(tok, "c") == 0 && n_c < MAX_LINES) {
      row = c_in[n_c++];
      want = 6;
    } else if (strcmp(tok, "r") == 0 && n_r < MAX_LINES) {
      row = r_in[n_r++];
      want = 10;
    } else {
      continue;
    }
    for (i = 0; i < want; i++) {
      tok = strtok(NULL, " \n");
      if (!tok) {
        fprintf(stderr, "%s: short line\n", path);
        fclose(f);
        return 0;
      }
      row[i] = unhex(tok);
    }
  }
  fclose(f);
  return 1;
}

static const FpiGains FUZZY_FORCE = {0.05, 0.1, 0.02};
static const FpiGains FUZZY_TORQUE = {0.5, 1.0, 0.02};
static const FpiGains PI_FORCE = {0.01, 0.002, 0.0};
static const FpiGains PI_TORQUE = {0.1, 0.02, 0.0};
static const FpiLimits FORCE_LIMITS = {0.05, -20.0, 20.0};
static const FpiLimits TORQUE_LIMITS = {0.05, -5.0, 5.0};

/* Variant 0: Table I singleton, Fz only (the shipped selection); 1: Table I centroid, 2:
 * MacVicar-Whelan singleton, 3: PI, all six axes. */
static void wrench_run(int variant) {
  FpiController axes[FPI_AXES];
  FpiAxisConfig cfg[FPI_AXES];
  FpiWrench w;
  FpiStiffnessEstimator est;
  FpiOscillationGuard guard;
  FpiController single;
  const FpiGainSchedule schedule = {0.8726646259971648, 0.5};
  const int pi = variant == 3;
  const uint32_t rules = variant == 2 ? FPI_RULES_MACVICAR_WHELAN : FPI_RULES_TABLE_1;
  const uint32_t defuzz = variant == 1 ? FPI_DEFUZZ_CENTROID : FPI_DEFUZZ_SINGLETON;
  const FpiGains *base = pi ? &PI_FORCE : &FUZZY_FORCE;
  double s0;
  size_t i, k;
  for (i = 0; i < FPI_AXES; i++) {
    const FpiGains *g = i < 3 ? (pi ? &PI_FORCE : &FUZZY_FORCE) : (pi ? &PI_TORQUE : &FUZZY_TORQUE);
    const FpiLimits *l = i < 3 ? &FORCE_LIMITS : &TORQUE_LIMITS;
    if (pi) {
      ok(fpi_pi_init(&axes[i], g, l), "pi_init");
    } else {
      ok(fpi_fuzzy_pi_init(&axes[i], rules, defuzz, g, l), "fuzzy_pi_init");
    }
    cfg[i].selected = (uint8_t)(variant == 0 ? i == 2 : 1);
    cfg[i].setpoint = i == 2 ? 5.0 : 0.0;
    cfg[i].deadband = i < 3 ? 0.1 : 0.01;
  }
  ok(fpi_wrench_init(&w, axes, cfg), "wrench_init");
  ok(fpi_stiffness_init(&est, 0.995, 1e4), "stiffness_init");
  ok(fpi_guard_init(&guard, 0.1, 200, 4, 0.125), "guard_init");
  ok(fpi_fuzzy_pi_init(&single, rules, defuzz, &FUZZY_FORCE, &FORCE_LIMITS), "single");
  ok(fpi_origin_slope(rules, defuzz, &s0), "origin_slope");
  printf("slope %d", variant);
  hex(s0);
  printf("\n");
  for (k = 0; k < n_c; k++) {
    FpiWrenchStep out;
    FpiStep one;
    FpiGains fg, pg;
    double kv, kest = 0.0, g, factor;
    int32_t backed;
    FpiStatus st;
    if (k == n_c / 2) {
      /* A schedule change in the middle: new gains and a tighter step on Fz. */
      const FpiLimits tight = {0.02, -20.0, 20.0};
      FpiGains ng = *base;
      ng.ki *= 0.5;
      ng.kx *= 2.0;
      ok(fpi_wrench_set_gains(&w, 2, &ng), "set_gains");
      ok(fpi_wrench_set_limits(&w, 2, &tight), "set_limits");
      ok(fpi_controller_set_gains(&single, &ng), "single set_gains");
      ok(fpi_controller_set_limits(&single, &tight), "single set_limits");
    }
    ok(fpi_wrench_step(&w, c_in[k], &out), "wrench_step");
    printf("w %d", variant);
    for (i = 0; i < FPI_AXES; i++) {
      hex(out.axes[i].e);
      hex(out.axes[i].de);
      hex(out.axes[i].du);
      hex(out.axes[i].u);
    }
    for (i = 0; i < FPI_AXES; i++) hex(out.correction[i]);
    printf("\n");
    ok(fpi_controller_step(&single, 5.0 - c_in[k][2], &one), "controller_step");
    printf("s %d", variant);
    hex(one.e);
    hex(one.de);
    hex(one.du);
    hex(one.u);
    printf("\n");
    ok(fpi_stiffness_update(&est, out.correction[2] * 1e-3, c_in[k][2]), "stiffness_update");
    ok(fpi_stiffness_value(&est, &kv), "stiffness_value");
    st = fpi_stiffness_estimate(&est, 1.0, 20, &kest);
    ok(st, "stiffness_estimate");
    printf("k %d %d", variant, (int)st);
    hex(kv);
    hex(kest);
    printf("\n");
    ok(fpi_guard_update(&guard, 5.0 - c_in[k][2], &backed, &factor), "guard_update");
    ok(fpi_schedule_step_gain(&schedule, kv * 1e-3, 1e-3, 0.02, &g), "step_gain");
    ok(fpi_schedule_fuzzy_gains(g * factor, base, s0, &fg), "fuzzy_gains");
    ok(fpi_schedule_pi_gains(&schedule, g * factor, kv * 1e-3, base, &pg), "pi_gains");
    printf("g %d %d", variant, (int)backed);
    hex(factor);
    hex(g);
    hex(fg.kp);
    hex(fg.ki);
    hex(fg.kx);
    hex(pg.kp);
    hex(pg.ki);
    hex(pg.kx);
    printf("\n");
  }
}

static void conditioning_run(void) {
  FpiConditioner c;
  FpiToolLoad tool = {0.8, {0.0, 0.0, 0.05}};
  size_t k;
  int i;
  double v[6];
  if (n_r == 0) return;
  ok(fpi_conditioner_init(&c, &tool, 100.0, 8000.0), "conditioner_init");
  ok(fpi_conditioner_tare(&c, 50), "tare");
  for (k = 0; k < n_r; k++) {
    double f[6], g[6];
    int32_t taring;
    if (k == n_r / 2) {
      tool.mass_kg += 0.012; /* a cup picked up */
      tool.com_m[2] = 0.08;
      ok(fpi_conditioner_set_tool(&c, &tool), "set_tool");
    }
    ok(fpi_conditioner_push(&c, r_in[k], r_in[k] + 6, f), "push");
    ok(fpi_conditioner_taring(&c, &taring), "taring");
    ok(fpi_gravity_wrench(&tool, r_in[k] + 6, g), "gravity_wrench");
    printf("f %d", (int)taring);
    for (i = 0; i < 6; i++) hex(f[i]);
    for (i = 0; i < 6; i++) hex(g[i]);
    printf("\n");
  }
  ok(fpi_conditioner_bias(&c, v), "bias");
  printf("bias");
  for (i = 0; i < 6; i++) hex(v[i]);
  printf("\n");
  ok(fpi_conditioner_contact(&c, v), "contact");
  printf("contact");
  for (i = 0; i < 6; i++) hex(v[i]);
  printf("\n");
}

/* Refused calls: the code, and the state unchanged afterwards. */
static void errors(void) {
  FpiController zeroed, c;
  FpiWrench w;
  FpiConditioner cond;
  FpiController axes[FPI_AXES];
  FpiAxisConfig cfg[FPI_AXES];
  FpiStep s;
  FpiGains bad_gain = {0.05, 0.0 / 0.0, 0.02};
  FpiLimits bad_limit = {0.05, 1.0, 20.0};
  FpiToolLoad tool = {0.8, {0.0, 0.0, 0.05}};
  FpiAxisConfig bad_axis = {1, 5.0, -1.0};
  double raw[6] = {0.0, 0.0, 1.0, 0.0, 0.0, 0.0};
  double q_bad[4] = {1.0, 0.1, 0.0, 0.0};
  double q[4] = {0.0, 1.0, 0.0, 0.0};
  double f[6], u = 0.0;
  int i;
  memset(&zeroed, 0, sizeof zeroed);
  printf("e uninitialised %d\n", (int)fpi_controller_step(&zeroed, 1.0, &s));
  printf("e null %d\n", (int)fpi_controller_step(NULL, 1.0, &s));
  printf("e null_out %d\n", (int)fpi_controller_step(&zeroed, 1.0, NULL));
  printf("e rules %d\n", (int)fpi_fuzzy_pi_init(&c, 7, FPI_DEFUZZ_SINGLETON, &FUZZY_FORCE, &FORCE_LIMITS));
  printf("e defuzz %d\n", (int)fpi_fuzzy_pi_init(&c, FPI_RULES_TABLE_1, 9, &FUZZY_FORCE, &FORCE_LIMITS));
  printf("e gain %d\n", (int)fpi_fuzzy_pi_init(&c, FPI_RULES_TABLE_1, FPI_DEFUZZ_SINGLETON, &bad_gain, &FORCE_LIMITS));
  printf("e limit %d\n", (int)fpi_pi_init(&c, &PI_FORCE, &bad_limit));
  ok(fpi_fuzzy_pi_init(&c, FPI_RULES_TABLE_1, FPI_DEFUZZ_SINGLETON, &FUZZY_FORCE, &FORCE_LIMITS), "init");
  ok(fpi_controller_step(&c, 3.0, &s), "step");
  printf("e nan %d", (int)fpi_controller_step(&c, 0.0 / 0.0, &s));
  ok(fpi_controller_output(&c, &u), "output");
  hex(u);
  ok(fpi_controller_step(&c, 2.0, &s), "step after nan");
  hex(s.de);
  printf("\n");
  printf("e set_gain %d\n", (int)fpi_controller_set_gains(&c, &bad_gain));
  for (i = 0; i < FPI_AXES; i++) {
    ok(fpi_pi_init(&axes[i], &PI_FORCE, &FORCE_LIMITS), "axis");
    cfg[i].selected = 1;
    cfg[i].setpoint = 0.0;
    cfg[i].deadband = 0.0;
  }
  axes[4] = zeroed;
  printf("e wrench_axis_uninitialised %d\n", (int)fpi_wrench_init(&w, axes, cfg));
  ok(fpi_pi_init(&axes[4], &PI_FORCE, &FORCE_LIMITS), "axis 4");
  ok(fpi_wrench_init(&w, axes, cfg), "wrench_init");
  printf("e axis %d\n", (int)fpi_wrench_set_axis(&w, 6, &cfg[0]));
  printf("e deadband %d\n", (int)fpi_wrench_set_axis(&w, 1, &bad_axis));
  raw[3] = 1.0 / 0.0;
  printf("e wrench_inf %d\n", (int)fpi_wrench_step(&w, raw, NULL));
  {
    FpiWrenchStep ws;
    printf("e wrench_inf_out %d\n", (int)fpi_wrench_step(&w, raw, &ws));
  }
  raw[3] = 0.0;
  ok(fpi_conditioner_init(&cond, &tool, 100.0, 8000.0), "conditioner_init");
  printf("e orientation %d\n", (int)fpi_conditioner_push(&cond, raw, q_bad, f));
  raw[1] = 0.0 / 0.0;
  printf("e sample %d\n", (int)fpi_conditioner_push(&cond, raw, q, f));
  printf("e rate %d\n", (int)fpi_conditioner_init(&cond, &tool, 100.0, 0.0));
  tool.mass_kg = -1.0;
  printf("e mass %d\n", (int)fpi_conditioner_init(&cond, &tool, 100.0, 8000.0));
  printf("e lambda %d\n", (int)fpi_stiffness_init(NULL, 2.0, 1e4));
  printf("names %s %s %s %s\n", fpi_status_name(FPI_OK), fpi_status_name(FPI_ERR_NON_FINITE),
         fpi_status_name(FPI_ERR_UNINITIALISED), fpi_status_name(12345));
  printf("version %s\n", fpi_version());
}

int main(int argc, char **argv) {
  int a, v;
  for (a = 1; a < argc; a++) {
    if (!load(argv[a])) return 1;
    printf("trace %d %zu %zu\n", a, n_c, n_r);
    for (v = 0; v < 4; v++) wrench_run(v);
    conditioning_run();
  }
  errors();
  return 0;
}
