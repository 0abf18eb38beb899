/* Bad controller configurations and short buffers through the C ABI (run under valgrind by
 * ffi/tests/config.rs): each is refused with its status, no handle is made, nothing is written
 * past a buffer, and the messages name the slot. Prints one line per case: `<case> <code>`. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vdcgen.h"

static void bad(const char *what, double *config, size_t len, size_t slot_offset, double value) {
  double saved = config[slot_offset];
  config[slot_offset] = value;
  VdcgenController *c = (VdcgenController *)&saved; /* not NULL: the call must clear it */
  int code = vdcgen_controller_new(config, len, &c);
  char msg[256];
  vdcgen_config_error_message(config, len, msg, sizeof msg);
  printf("%s %d %s %s\n", what, code, c == NULL ? "null" : "HANDLE", msg);
  if (c != NULL && c != (VdcgenController *)&saved) vdcgen_controller_free(c);
  config[slot_offset] = saved;
}

int main(void) {
  VdcgenModelInfo info;
  if (vdcgen_model_info(&info) != VDCGEN_OK) return 1;
  size_t n = info.controller_config_len;
  /* One guard value past the end: a short length must leave it (and everything) untouched. */
  double *config = malloc((n + 1) * sizeof(double));
  if (!config) return 1;
  for (size_t i = 0; i <= n; i++) config[i] = -7.0;
  printf("short_default %d %g\n", vdcgen_controller_default_config(config, n - 1), config[0]);
  printf("default %d %g\n", vdcgen_controller_default_config(config, n), config[n]);
  /* sample_time is the first value, joint_gain the next `coordinates`. */
  bad("sample_time_zero", config, n, 0, 0.0);
  bad("sample_time_nan", config, n, 0, NAN);
  bad("sample_time_negative", config, n, 0, -1e-3);
  bad("gain_nan", config, n, 1, NAN);
  bad("gain_negative", config, n, 1, -5.0);
  VdcgenController *c = NULL;
  printf("wrong_length %d %s\n", vdcgen_controller_new(config, n - 1, &c), c == NULL ? "null" : "HANDLE");
  printf("good %d\n", vdcgen_controller_new(config, n, &c));
  /* A command buffer one short is refused before the tick, and not written. */
  double *theta = calloc(info.coordinates, sizeof(double));
  double *pa = calloc(info.cylinders, sizeof(double));
  double *pb = calloc(info.cylinders, sizeof(double));
  double *command = malloc(info.command_len * sizeof(double));
  if (!theta || !pa || !pb || !command) return 1;
  vdcgen_home(theta, info.coordinates);
  for (size_t i = 0; i < info.cylinders; i++) {
    pa[i] = 100e5;
    pb[i] = 80e5;
  }
  for (size_t i = 0; i < info.command_len; i++) command[i] = -7.0;
  VdcgenMeasurement m = {theta, NULL, pa, pb, 190e5, 10e5};
  VdcgenReference r = {VDCGEN_REFERENCE_JOINT, theta, NULL, NULL};
  printf("short_command %d %g\n", vdcgen_controller_step(c, &m, &r, command, info.command_len - 1), command[0]);
  printf("step %d\n", vdcgen_controller_step(c, &m, &r, command, info.command_len));
  double forces[1] = {-7.0};
  printf("short_forces %d %g\n", vdcgen_cylinder_forces(theta, NULL, NULL, NULL, forces, 1 < info.cylinders ? 1 : 0),
         forces[0]);
  vdcgen_controller_free(c);
  free(theta);
  free(pa);
  free(pb);
  free(command);
  free(config);
  return 0;
}
