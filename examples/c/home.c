/* vdcgen from C: the cylinder forces at home, the full evaluation, the identification
 * regressor, the runtime parameters, one controller tick and an error case (a NaN input),
 * against the static library of crate vdcgen-ffi.
 *
 *   cargo build -p vdcgen-ffi --release
 *   cc -std=c99 -Wall -I../../ffi/include home.c ../../target/release/libvdcgen_ffi.a \
 *      -lm -lpthread -ldl -o home && ./home
 *
 * Output: one "key values…" line per result (ffi/tests/c_example.rs parses it). Doubles are
 * printed with %.17g, which reads back to the same bits. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "vdcgen.h"

/* Prints the message of `code` and exits when it is not VDCGEN_OK. */
static void check(int code, const char *what) {
  if (code != VDCGEN_OK) {
    char msg[256];
    vdcgen_error_message(code, msg, sizeof msg);
    fprintf(stderr, "%s: error %d: %s\n", what, code, msg);
    exit(1);
  }
}

static void print_values(const char *key, const double *v, size_t n) {
  printf("%s", key);
  for (size_t i = 0; i < n; i++) printf(" %.17g", v[i]);
  printf("\n");
}

int main(void) {
  VdcgenModelInfo info;
  check(vdcgen_model_info(&info), "model info");
  if (info.abi_version != VDCGEN_ABI_VERSION) {
    fprintf(stderr, "library ABI %u, header ABI %d\n", info.abi_version, VDCGEN_ABI_VERSION);
    return 1;
  }
  char name[64];
  check(vdcgen_name(VDCGEN_NAME_MODEL, 0, name, sizeof name), "model name");
  printf("model %s coordinates %zu cylinders %zu\n", name, info.coordinates, info.cylinders);

  /* Every array's length is the model's: allocate from the info. */
  double *theta = calloc(info.coordinates, sizeof(double));
  double *forces = calloc(info.cylinders, sizeof(double));
  double *solution = calloc(info.solution_len, sizeof(double));
  double *command = calloc(info.command_len, sizeof(double));
  double *pa = calloc(info.cylinders, sizeof(double));
  double *pb = calloc(info.cylinders, sizeof(double));
  if (!theta || !forces || !solution || !command || !pa || !pb) return 1;

  /* The cylinder forces that hold the manipulator still at home (no rates, no load). */
  check(vdcgen_home(theta, info.coordinates), "home");
  print_values("home", theta, info.coordinates);
  check(vdcgen_cylinder_forces(theta, NULL, NULL, NULL, forces, info.cylinders), "cylinder forces");
  for (size_t i = 0; i < info.cylinders; i++) {
    check(vdcgen_name(VDCGEN_NAME_CYLINDER, i, name, sizeof name), "cylinder name");
    printf("# %-10s %12.2f N\n", name, forces[i]);
  }
  print_values("forces", forces, info.cylinders);

  /* Everything, flat: the forces again at the layout's offset. */
  VdcgenSolutionLayout layout;
  check(vdcgen_solution_layout(&layout), "layout");
  check(vdcgen_evaluate(theta, NULL, NULL, NULL, solution, info.solution_len), "evaluate");
  print_values("evaluate_forces", solution + layout.actuator_forces, info.cylinders);
  print_values("strokes", solution + layout.strokes, info.cylinders);

  /* The identification regressor: the forces are linear in the standard parameters π,
   * a = Y π + a_wrench (Y: actuators × regressor_parameters, row-major, then a_wrench). */
  double *regressor = calloc(info.regressor_len, sizeof(double));
  double *pi = calloc(info.regressor_parameters, sizeof(double));
  double *linear = calloc(info.cylinders, sizeof(double));
  if (!regressor || !pi || !linear) return 1;
  check(vdcgen_regressor(theta, NULL, NULL, NULL, regressor, info.regressor_len), "regressor");
  check(vdcgen_regressor_parameters(pi, info.regressor_parameters), "regressor parameters");
  const double *wrench_part = regressor + info.actuators * info.regressor_parameters;
  for (size_t i = 0; i < info.cylinders; i++) {
    double sum = wrench_part[i];
    for (size_t k = 0; k < info.regressor_parameters; k++)
      sum += regressor[i * info.regressor_parameters + k] * pi[k];
    linear[i] = sum;
  }
  print_values("regressor_forces", linear, info.cylinders);

  /* Runtime parameters (the model's `runtime_parameters:`; none in the default model): the
   * forces at the model file's values, passed explicitly, are the plain call's. */
  double *params = calloc(info.parameters + 1, sizeof(double));
  if (!params) return 1;
  check(vdcgen_default_parameters(params, info.parameters + 1), "default parameters");
  check(vdcgen_cylinder_forces_with_parameters(theta, NULL, NULL, NULL, params, linear, info.cylinders), "forces with parameters");
  printf("parameters %zu\n", info.parameters);
  print_values("forces_with_parameters", linear, info.cylinders);
  free(regressor);
  free(pi);
  free(linear);
  free(params);

  /* One controller tick (default configuration), holding home; θ̇ not measured (NULL). */
  VdcgenController *controller = NULL;
  check(vdcgen_controller_new(NULL, 0, &controller), "controller");
  for (size_t i = 0; i < info.cylinders; i++) {
    pa[i] = 100e5;
    pb[i] = 80e5;
  }
  VdcgenMeasurement m = {theta, NULL, pa, pb, 190e5, 10e5};
  VdcgenReference r = {VDCGEN_REFERENCE_JOINT, theta, NULL, NULL};
  check(vdcgen_controller_step(controller, &m, &r, command, info.command_len), "controller step");
  print_values("command", command, info.command_len);

  /* An error: θ₀ = NaN. The forces are refused with a code, a message and a located message. */
  theta[0] = NAN;
  int code = vdcgen_cylinder_forces(theta, NULL, NULL, NULL, forces, info.cylinders);
  char msg[256], detail[256];
  vdcgen_error_message(code, msg, sizeof msg);
  vdcgen_state_error_message(theta, NULL, NULL, NULL, detail, sizeof detail);
  printf("nan_code %d\nnan_message %s\nnan_detail %s\n", code, msg, detail);

  /* The controller refuses the tick too, writes the safe command and keeps its state. */
  code = vdcgen_controller_step(controller, &m, &r, command, info.command_len);
  vdcgen_controller_last_error(controller, detail, sizeof detail);
  printf("tick_nan_code %d\ntick_nan_detail %s\n", code, detail);
  print_values("safe_command", command, info.command_len);

  /* NULL pointers are refused, not dereferenced. */
  printf("null_code %d\n", vdcgen_cylinder_forces(NULL, NULL, NULL, NULL, forces, info.cylinders));

  vdcgen_controller_free(controller);
  free(theta);
  free(forces);
  free(solution);
  free(command);
  free(pa);
  free(pb);
  return 0;
}
