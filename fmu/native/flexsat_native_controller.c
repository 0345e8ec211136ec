/*
 * flexsat native controller FMU: FMI 2.0 Co-Simulation in C, the twin of the pythonfmu controller
 * (fmu/slaves/flexsat_controller_model.py) without its sensor noise.
 *
 * The continuous PD law designed for the rigid inertia J (controllers.attitude.pd_controller):
 *
 *     K(s) = Kp + Kd s / (1 + s / wd),   Kp = J wc^2,  Kd = 2 zeta_c J wc,  wd = derivative_filter wc,
 *
 * mapped to discrete time with Tustin, s = (2 / T) (z - 1) / (z + 1), T = dt
 * (controllers.attitude.discrete_controller).  In closed form, with g = 2 / (2 + wd T):
 *
 *     s / (s + wd)  ->  g (z - 1) / (z - p),     p = (2 - wd T) / (2 + wd T)
 *     K(z) = D + r / (z - p),   D = Kp + Kd wd g,   r = Kd wd g (p - 1) = -4 Kd wd^2 T / (2 + wd T)^2
 *
 * realized with one state (B = 1): x_{k+1} = p x_k + e_k, torque_k = -(r x_k + D e_k), e_k = attitude_k -
 * attitude_reference_k.  p, r, D are computed from the parameters (at fmi2ExitInitializationMode, or when
 * read before) and readable as the calculated parameters tustin_pole, tustin_residue, tustin_feedthrough
 * (the transfer function's pole, the residue C B and D of any realization: control.c2d's agree).
 *
 * torque has direct feed-through (D != 0): it is computed when read from the state and the current
 * inputs, so a Gauss-Seidel master sets attitude, reads torque, then steps.  Each fmi2DoStep advances
 * exactly one sample: a communicationStepSize other than dt (relative tolerance 1e-9, as the pythonfmu
 * controller) is fmi2Error naming the required dt.
 *
 * Sensor noise: none.  The pythonfmu controller draws its noise from numpy.random.default_rng(seed), a
 * generator this C code cannot reproduce, so noise_std is kept for interface compatibility but only 0 is
 * accepted (any other value: fmi2Error naming noise_std); seed is accepted (an Integer >= 0) and has no
 * effect.
 *
 * Names, value references 0 .. 9, units, bounds and start values are those of the pythonfmu controller,
 * from the generated header flexsat_native_controller_data.h (fmu/native_loop.py); 10 .. 12 are the
 * Tustin coefficients.  Parameters are fixed (set before or during initialization).  A bad value (not
 * finite, out of its range) is refused by fmi2SetReal with fmi2Error and a logged message naming the
 * variable, the value and the range; the value is not taken.
 *
 * Calling sequence (FMI 2.0 Co-Simulation state machine): instantiated -> initialization mode -> step
 * complete -> terminated; fmi2Reset returns to instantiated.  After an fmi2Error (other than a refused
 * overflow, which leaves the instance as it was) the instance is in its error state: only fmi2Get*, the
 * FMU state functions, fmi2Reset and fmi2FreeInstance are then allowed.  FMU states (get, set, free) are
 * supported, serialization is not (canSerializeFMUstate = false).  Plain C99, no mutable static data:
 * every instance owns its data, allocated with the importer's allocateMemory/freeMemory.
 *
 * Build: cc -std=c99 -O2 -shared -fPIC flexsat_native_controller.c -lm
 */

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

/* -- the variable table (filled by the generated header) ------------------------------------------- */

enum { KIND_PARAMETER, KIND_INPUT, KIND_OUTPUT, KIND_CALCULATED };
enum { TYPE_REAL, TYPE_INTEGER };

typedef struct {
    const char *name;
    int kind;           /* KIND_* */
    int type;           /* TYPE_* */
    double start;
    int has_low, low_open;
    double low;
    int has_high, high_open;
    double high;
    const char *note;   /* appended to the message of a refused value */
} VariableInfo;

#include "flexsat_native_controller_data.h"

#define NV FLEXSAT_N_VARIABLES
#define INSTANCE_MAGIC 0x464c5843u  /* "FLXC" */
#define STATE_MAGIC 0x464c5844u
#define FREED_MAGIC 0xdeadf1e5u
#define MESSAGE_SIZE 640
#define STEP_TOLERANCE 1e-9         /* relative: |h - dt| <= STEP_TOLERANCE dt */

enum {
    MODE_INSTANTIATED = 1 << 0,
    MODE_INITIALIZATION = 1 << 1,
    MODE_STEP_COMPLETE = 1 << 2,
    MODE_TERMINATED = 1 << 3,
    MODE_ERROR = 1 << 4
};
#define MODE_ANY (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP_COMPLETE | MODE_TERMINATED | MODE_ERROR)
#define MODE_READABLE (MODE_INITIALIZATION | MODE_STEP_COMPLETE | MODE_TERMINATED | MODE_ERROR)

/* the evolving data: what an FMU state holds */
typedef struct {
    int mode;
    double time;
    double v[NV];       /* every variable by value reference (Integers as exact doubles; outputs unused) */
    double x;           /* the controller state */
} Dynamic;

#include "flexsat_native_cs.h"

/* -- the model ---------------------------------------------------------------------------------------- */

typedef struct {
    double pole, residue, feedthrough;
} Tustin;

/* The Tustin coefficients of the PD with filtered derivative (see the top of this file). */
static Tustin tustin(const Dynamic *d) {
    Tustin t;
    const double j = d->v[FLEXSAT_VR_INERTIA], w = d->v[FLEXSAT_VR_BANDWIDTH];
    const double kp = j * w * w, kd = 2.0 * d->v[FLEXSAT_VR_DAMPING] * j * w;
    const double wd = d->v[FLEXSAT_VR_DERIVATIVE_FILTER] * w, T = d->v[FLEXSAT_VR_DT];
    const double den = 2.0 + wd * T;
    t.pole = (2.0 - wd * T) / den;
    t.feedthrough = kp + 2.0 * kd * wd / den;
    t.residue = -4.0 * kd * wd * wd * T / (den * den);
    return t;
}

static double error_signal(const Dynamic *d) {
    return (d->v[FLEXSAT_VR_ATTITUDE] + 0.0) - d->v[FLEXSAT_VR_ATTITUDE_REFERENCE];
}

/* The value of output or calculated parameter `k`: 0 if it is finite, else 1 (value still written). */
static int compute(const Instance *s, int k, double *value) {
    const Tustin t = tustin(&s->d);
    if (k == FLEXSAT_VR_TORQUE) *value = -(t.residue * s->d.x + t.feedthrough * error_signal(&s->d));
    else if (k == FLEXSAT_VR_TUSTIN_POLE) *value = t.pole;
    else if (k == FLEXSAT_VR_TUSTIN_RESIDUE) *value = t.residue;
    else *value = t.feedthrough;
    return is_finite(*value) ? 0 : 1;
}

/* The checks of the parameters together (each is range-checked when set). */
static fmi2Status check_parameters(Instance *s, const char *function) {
    char a[40];
    const Tustin t = tustin(&s->d);
    if (!(is_finite(t.pole) && is_finite(t.residue) && is_finite(t.feedthrough)))
        return fail(s, "%s: the Tustin coefficients of inertia, bandwidth, damping, derivative_filter and dt are "
                       "not finite (overflow: inertia = %s kg m^2 is too large for these gains)", function,
                    number(s->d.v[FLEXSAT_VR_INERTIA], a, sizeof a));
    return fmi2OK;
}

/* One sample: 0, or 1 if the state would overflow (nothing changed). */
static int advance(Instance *s) {
    const Tustin t = tustin(&s->d);
    const double next = t.pole * s->d.x + error_signal(&s->d);
    if (!is_finite(next)) return 1;
    s->d.x = next;
    return 0;
}

/* The controller state at initialization (the pythonfmu controller's zeros). */
static void reset_memory(Instance *s) {
    s->d.x = 0.0;
}

static fmi2Status step(Instance *s, double t, double h) {
    char a[40], b[40], e[40], r[40];
    const double dt = s->d.v[FLEXSAT_VR_DT];
    if (fabs(h - dt) > STEP_TOLERANCE * dt)
        return fail(s, "fmi2DoStep: communicationStepSize = %s s must equal the controller's sample time dt = %s s: "
                       "each fmi2DoStep advances exactly one sample", number(h, a, sizeof a), number(dt, b, sizeof b));
    if (advance(s))
        return refuse(s, "fmi2DoStep: the controller state overflows from t = %s s with attitude = %s rad, "
                         "attitude_reference = %s rad (step not taken, the instance is unchanged)",
                      number(t, a, sizeof a), number(s->d.v[FLEXSAT_VR_ATTITUDE], e, sizeof e),
                      number(s->d.v[FLEXSAT_VR_ATTITUDE_REFERENCE], r, sizeof r));
    return fmi2OK;
}

#include "flexsat_native_cs_api.h"
