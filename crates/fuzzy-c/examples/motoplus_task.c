/* The call sequence of a MotoPlus task that runs the fuzzy-PI contact controller on the robot
 * controller itself, as plain C against fuzzy_pi.h. The MotoPlus SDK cannot be built on the
 * machines this project is tested on, so its calls are stood in for by the functions marked
 * STAND-IN below: in a real task the loop waits on the interpolation clock
 * (mpClkAnnounce(MP_INTERPOLATION_CLK)), reads the F/T sensor (over Ethernet or the controller's
 * sensor interface), takes the flange orientation from the controller, and sends the correction
 * as a position increment (mpExRcsIncrementMove, or mpMeiIncrementMove on older controllers) in
 * the units that call takes. tests/embedding_examples.rs compiles this file and runs it against
 * a spring. */
#include "fuzzy_pi.h"

#include <stdio.h>

/* --- STAND-INs for the controller's API (not MotoPlus). --- */
static double surface_mm = 0.0; /* the spring the stand-in robot presses */
static double pressed_mm = 0.0;
static int cycle = 0;
static int wait_interpolation_clock(void) { return cycle++ < 4000 ? 0 : -1; }
static int read_ft_sensor(double raw[6]) {
  const double contact_n = cycle > 300 ? 2.0 * (pressed_mm - surface_mm) : 0.0;
  raw[0] = raw[1] = raw[3] = raw[4] = raw[5] = 0.0;
  raw[2] = 0.8 * 9.80665 - (contact_n > 0.0 ? contact_n : 0.0);
  return 0;
}
static void read_sensor_orientation(double q_wxyz[4]) {
  q_wxyz[0] = 0.0; q_wxyz[1] = 1.0; q_wxyz[2] = 0.0; q_wxyz[3] = 0.0; /* tool down */
}
static int send_increment_mm(const double d_mm[6]) { pressed_mm += d_mm[2]; return 0; }
static void hold_robot(const char *why) { fprintf(stderr, "hold: %s\n", why); }
/* --- end of STAND-INs --- */

/* All state lives in statics: no allocation on the controller, sizes known at link time. */
static FpiConditioner conditioner;
static FpiWrench wrench;

static int setup(void) {
  const FpiToolLoad tool = {0.8, {0.0, 0.0, 0.05}};
  const FpiGains force = {0.05, 0.1, 0.02}, torque = {0.5, 1.0, 0.02};
  const FpiLimits mm = {0.05, -20.0, 20.0}, deg = {0.05, -5.0, 5.0};
  FpiController axes[FPI_AXES];
  FpiAxisConfig config[FPI_AXES] = {{0, 0.0, 0.0}};
  int i;
  for (i = 0; i < FPI_AXES; i++) {
    FpiStatus s = fpi_fuzzy_pi_init(&axes[i], FPI_RULES_TABLE_1, FPI_DEFUZZ_SINGLETON,
                                    i < 3 ? &force : &torque, i < 3 ? &mm : &deg);
    if (s != FPI_OK) return s;
    config[i].deadband = i < 3 ? 0.1 : 0.01;
  }
  config[2].selected = 1; /* 5 N along the tool axis */
  config[2].setpoint = 5.0;
  if (fpi_wrench_init(&wrench, axes, config) != FPI_OK) return -1;
  if (fpi_conditioner_init(&conditioner, &tool, 30.0, 1000.0) != FPI_OK) return -1;
  return fpi_conditioner_tare(&conditioner, 200); /* the robot stands still meanwhile */
}

/* One interpolation cycle. Any error code: hold the robot and stop the task (a non-finite
 * sample is a sensor fault; FPI_ERR_UNINITIALISED or FPI_ERR_PANIC is a bug). */
static FpiStatus cycle_once(void) {
  double raw[6], q[4], filtered[6];
  int32_t taring = 0;
  FpiWrenchStep step;
  FpiStatus s;
  static double last[6];
  double d[6];
  int i;
  if (read_ft_sensor(raw) != 0) return FPI_ERR_NON_FINITE;
  read_sensor_orientation(q);
  if ((s = fpi_conditioner_push(&conditioner, raw, q, filtered)) != FPI_OK) return s;
  if ((s = fpi_conditioner_taring(&conditioner, &taring)) != FPI_OK || taring) return s;
  if ((s = fpi_wrench_step(&wrench, filtered, &step)) != FPI_OK) return s;
  /* The controller's output is the total correction u (mm, deg); the increment API wants the
   * change since the last cycle. */
  for (i = 0; i < 6; i++) {
    d[i] = step.correction[i] - last[i];
    last[i] = step.correction[i];
  }
  return send_increment_mm(d) == 0 ? FPI_OK : FPI_ERR_INVALID_ARGUMENT;
}

int main(void) {
  FpiStatus s = setup();
  if (s != FPI_OK) {
    fprintf(stderr, "setup: %s\n", fpi_status_name(s));
    return 1;
  }
  while (wait_interpolation_clock() == 0) {
    s = cycle_once();
    if (s != FPI_OK) {
      hold_robot(fpi_status_name(s));
      return 1;
    }
  }
  printf("contact force %.2f N\n", 2.0 * pressed_mm);
  return (2.0 * pressed_mm > 4.5 && 2.0 * pressed_mm < 5.5) ? 0 : 1;
}
