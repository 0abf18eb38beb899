/* vdcgen_sfun.c: a Level-2 C MEX S-function around the vdcgen C library (crate vdcgen-ffi):
 * the VDC controller of the compiled-in model, one tick per sample time.
 *
 * UNTESTED HERE: no MATLAB on the machines vdcgen is developed on. See README.md.
 *
 * Inputs (all double vectors, sizes from vdcgen_model_info):
 *   0: theta          (coordinates)
 *   1: pressure_a     (cylinders)
 *   2: pressure_b     (cylinders)
 *   3: supply, return (2)
 *   4: theta_d        (coordinates, joint reference; its rate and acceleration taken as zero)
 * Outputs:
 *   0: command        (command_len: valves in [-1, 1], cylinder forces, drive torques, θ̇)
 *   1: status         (1: the vdcgen status code of the tick, VDCGEN_OK = 0)
 * Parameter 0: the sample time, s (use the configuration's first value: 0.001 by default).
 *
 * Build (MATLAB, from this directory, after `cargo build -p vdcgen-ffi --release`):
 *   mex -I../../ffi/include vdcgen_sfun.c ../../target/release/libvdcgen_ffi.a -lm -lpthread -ldl
 * (Windows/MSVC: link vdcgen_ffi.lib and ws2_32.lib userenv.lib ntdll.lib bcrypt.lib.)
 */
#define S_FUNCTION_NAME vdcgen_sfun
#define S_FUNCTION_LEVEL 2

#include "simstruc.h"
#include "vdcgen.h"

static VdcgenModelInfo info;

static void mdlInitializeSizes(SimStruct *S) {
  ssSetNumSFcnParams(S, 1);
  if (ssGetNumSFcnParams(S) != ssGetSFcnParamsCount(S)) return;
  if (vdcgen_model_info(&info) != VDCGEN_OK || info.abi_version != VDCGEN_ABI_VERSION) {
    ssSetErrorStatus(S, "vdcgen: library and header ABI differ");
    return;
  }
  if (!ssSetNumInputPorts(S, 5)) return;
  ssSetInputPortWidth(S, 0, (int_T)info.coordinates);
  ssSetInputPortWidth(S, 1, (int_T)info.cylinders);
  ssSetInputPortWidth(S, 2, (int_T)info.cylinders);
  ssSetInputPortWidth(S, 3, 2);
  ssSetInputPortWidth(S, 4, (int_T)info.coordinates);
  for (int_T i = 0; i < 5; i++) {
    ssSetInputPortDirectFeedThrough(S, i, 1);
    ssSetInputPortRequiredContiguous(S, i, 1);
  }
  if (!ssSetNumOutputPorts(S, 2)) return;
  ssSetOutputPortWidth(S, 0, (int_T)info.command_len);
  ssSetOutputPortWidth(S, 1, 1);
  ssSetNumSampleTimes(S, 1);
  ssSetNumPWork(S, 1); /* the controller handle: one per block instance, no global state */
  ssSetOptions(S, SS_OPTION_EXCEPTION_FREE_CODE);
}

static void mdlInitializeSampleTimes(SimStruct *S) {
  ssSetSampleTime(S, 0, mxGetScalar(ssGetSFcnParam(S, 0)));
  ssSetOffsetTime(S, 0, 0.0);
}

#define MDL_START
static void mdlStart(SimStruct *S) {
  VdcgenController *c = NULL;
  if (vdcgen_controller_new(NULL, 0, &c) != VDCGEN_OK) {
    ssSetErrorStatus(S, "vdcgen: cannot create the controller");
    return;
  }
  ssGetPWork(S)[0] = c;
}

static void mdlOutputs(SimStruct *S, int_T tid) {
  VdcgenController *c = (VdcgenController *)ssGetPWork(S)[0];
  const real_T *pr = ssGetInputPortRealSignal(S, 3);
  VdcgenMeasurement m = {ssGetInputPortRealSignal(S, 0), NULL, ssGetInputPortRealSignal(S, 1),
                         ssGetInputPortRealSignal(S, 2), pr[0], pr[1]};
  VdcgenReference r = {VDCGEN_REFERENCE_JOINT, ssGetInputPortRealSignal(S, 4), NULL, NULL};
  /* On a refused tick the library writes the safe command (all zeros) and keeps its state. */
  int code = vdcgen_controller_step(c, &m, &r, ssGetOutputPortRealSignal(S, 0),
                                     (size_t)ssGetOutputPortWidth(S, 0));
  ssGetOutputPortRealSignal(S, 1)[0] = (real_T)code;
  (void)tid;
}

static void mdlTerminate(SimStruct *S) {
  vdcgen_controller_free((VdcgenController *)ssGetPWork(S)[0]);
  ssGetPWork(S)[0] = NULL;
}

#ifdef MATLAB_MEX_FILE
#include "simulink.c"
#else
#include "cg_sfun.h"
#endif
