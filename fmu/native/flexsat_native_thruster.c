/*
 * flexsat native thruster FMU: FMI 2.0 Co-Simulation in C, the twin of the pythonfmu thruster
 * (fmu/slaves/flexsat_thruster_model.py): the microthruster disturbance and the control thruster chain
 * of controllers.thrusters.
 *
 * - The disturbance, TriangularIntensity: the thrust rises linearly from 0 to peak (N) over rise_time
 *   (s), falls back to 0 at period (s), and repeats: with phase = t mod period (numpy.mod: in
 *   [0, period)), thruster = peak phase / rise_time while phase < rise_time, else
 *   peak (period - phase) / (period - rise_time).  Output thruster (N) is a function of time only: at
 *   each communication point t (startTime, then currentCommunicationPoint + communicationStepSize)
 *   it is the intensity at t, held by the importer over the next step.
 * - The actuator chain: torque_command (N m) -> command = saturation(torque_command / max_torque, 1)
 *   (TorqueCommand) -> PWPFModulator: firing = SchmittTrigger(filter) (on at |filter| >=
 *   pwpf_on_threshold, off when firing filter < pwpf_on_threshold - pwpf_hysteresis), then the filter
 *   stepped exactly with the firing held, filter <- target + (filter - target) exp(-dt / tau),
 *   target = pwpf_gain (command - firing) -> firing (Integer output, -1, 0, +1) -> the OnOffThruster
 *   pair (thrust max_torque / lever_arm at lever_arm; a firing lasts at least min_on_time, with the
 *   tolerance 1e-9 dt of OnOffThruster) -> torque (N m), the mean torque of the pair over the step.
 *   The outputs of a step are computed from the current torque_command and the memory at the start of
 *   the step (direct feed-through); fmi2DoStep then advances the memory by one sample: a
 *   communicationStepSize other than dt (relative tolerance 1e-9) is fmi2Error naming the required dt.
 *
 * Names, value references, units, bounds and start values are those of the pythonfmu thruster, from the
 * generated header flexsat_native_thruster_data.h (fmu/native_loop.py).  Parameters are fixed (set
 * before or during initialization).  A value out of its own range (not finite, not > 0, ...) is
 * refused by fmi2SetReal with fmi2Error and a logged message naming the variable, the value and the
 * range (the value is not taken); the ranges that depend on another parameter (rise_time < period,
 * pwpf_hysteresis <= pwpf_on_threshold, min_on_time <= dt) are checked by fmi2ExitInitializationMode,
 * fmi2Error naming the parameter.
 *
 * Calling sequence, error state, FMU states (no serialization), memory: as flexsat_native_controller.c.
 * Plain C99, no mutable static data.
 *
 * Build: cc -std=c99 -O2 -shared -fPIC flexsat_native_thruster.c -lm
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

#include "flexsat_native_thruster_data.h"

#define NV FLEXSAT_N_VARIABLES
#define INSTANCE_MAGIC 0x464c5854u  /* "FLXT" */
#define STATE_MAGIC 0x464c5855u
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

/* the memory of the actuator chain (controllers.thrusters): PWPF filter and trigger output, the pair's
 * commanded level, time since the firing began, total impulse (N s), number of firings */
typedef struct {
    double filter, trigger, level, on_for, impulse, firings;
} Memory;

/* the evolving data: what an FMU state holds */
typedef struct {
    int mode;
    double time;
    double v[NV];       /* every variable by value reference (Integers as exact doubles; outputs unused) */
    Memory m;           /* the actuator chain's memory at the current communication point */
} Dynamic;

#include "flexsat_native_cs.h"

/* -- the model ---------------------------------------------------------------------------------------- */

/* The disturbance at time t (TriangularIntensity.value). */
static double intensity(const Dynamic *d, double t) {
    const double peak = d->v[FLEXSAT_VR_PEAK], rise = d->v[FLEXSAT_VR_RISE_TIME];
    const double period = d->v[FLEXSAT_VR_PERIOD];
    double phase = fmod(t, period);             /* numpy.mod: the sign of the divisor */
    if (phase != 0.0 && (phase < 0.0) != (period < 0.0)) phase += period;
    if (phase < rise) return peak * phase / rise;
    return peak * (period - phase) / (period - rise);
}

/* SchmittTrigger.update: the new output for `value`, given the current output `state`. */
static double trigger(double state, double value, double on, double off) {
    if (state == 0.0) {
        if (value >= on) return 1.0;
        if (value <= -on) return -1.0;
        return 0.0;
    }
    if (state * value < off) {
        if (value >= on) return 1.0;
        if (value <= -on) return -1.0;
        return 0.0;
    }
    return state;
}

typedef struct {
    double torque, firing;
    Memory next;            /* the memory after the step */
} Evaluation;

/* The step from the current point with the current torque_command (TorqueCommand, PWPFModulator.step,
 * OnOffThruster.step, in the order and with the operations of controllers.thrusters). */
static Evaluation evaluate(const Dynamic *d) {
    Evaluation e;
    Memory m = d->m;
    const double dt = d->v[FLEXSAT_VR_DT], max_torque = d->v[FLEXSAT_VR_MAX_TORQUE];
    const double gain = d->v[FLEXSAT_VR_PWPF_GAIN], tau = d->v[FLEXSAT_VR_PWPF_TIME_CONSTANT];
    const double on = d->v[FLEXSAT_VR_PWPF_ON_THRESHOLD], off = on - d->v[FLEXSAT_VR_PWPF_HYSTERESIS];
    const double lever_arm = d->v[FLEXSAT_VR_LEVER_ARM], thrust = max_torque / lever_arm;
    const double min_on = d->v[FLEXSAT_VR_MIN_ON_TIME];
    double command = d->v[FLEXSAT_VR_TORQUE_COMMAND] / max_torque, firing, target, level, mean;
    command = command < -1.0 ? -1.0 : command;      /* saturation: min(max(value, -1), 1) */
    command = command > 1.0 ? 1.0 : command;
    /* PWPF modulator */
    firing = trigger(m.trigger, m.filter, on, off);
    m.trigger = firing;
    target = gain * (command - firing);
    m.filter = target + (m.filter - target) * exp(-dt / tau);
    /* on-off thruster pair */
    level = firing > 0.0 ? 1.0 : firing < 0.0 ? -1.0 : 0.0;
    if (level != m.level) {
        if (m.level != 0.0 && m.on_for < min_on - 1e-9 * dt) {
            level = m.level;                /* hold the firing to its minimum on-time */
        } else {
            if (level != 0.0) m.firings += 1.0;
            m.level = level;
            m.on_for = 0.0;
        }
    }
    if (m.level != 0.0) m.on_for += dt;
    mean = m.level * thrust;
    m.impulse += fabs(mean) * dt;
    e.torque = mean * lever_arm;
    e.firing = firing;
    e.next = m;
    return e;
}

/* The value of output `k`: 0 if it is finite, else 1 (value still written). */
static int compute(const Instance *s, int k, double *value) {
    if (k == FLEXSAT_VR_THRUSTER) {
        *value = intensity(&s->d, s->d.time);
    } else {
        const Evaluation e = evaluate(&s->d);
        *value = k == FLEXSAT_VR_FIRING ? e.firing : e.torque;
    }
    return is_finite(*value) ? 0 : 1;
}

/* The ranges that depend on another parameter (each is range-checked on its own when set). */
static fmi2Status check_parameters(Instance *s, const char *function) {
    char a[40], b[40];
    const double *v = s->d.v;
    if (!(v[FLEXSAT_VR_RISE_TIME] < v[FLEXSAT_VR_PERIOD]))
        return fail(s, "%s: rise_time = %s s is out of range: accepted range is (0, period) = (0, %s) s", function,
                    number(v[FLEXSAT_VR_RISE_TIME], a, sizeof a), number(v[FLEXSAT_VR_PERIOD], b, sizeof b));
    if (!(v[FLEXSAT_VR_PWPF_HYSTERESIS] <= v[FLEXSAT_VR_PWPF_ON_THRESHOLD]))
        return fail(s, "%s: pwpf_hysteresis = %s is out of range: accepted range is [0, pwpf_on_threshold] = "
                       "[0, %s] (the off threshold pwpf_on_threshold - pwpf_hysteresis must be >= 0)", function,
                    number(v[FLEXSAT_VR_PWPF_HYSTERESIS], a, sizeof a),
                    number(v[FLEXSAT_VR_PWPF_ON_THRESHOLD], b, sizeof b));
    if (!(v[FLEXSAT_VR_MIN_ON_TIME] <= v[FLEXSAT_VR_DT]))
        return fail(s, "%s: min_on_time = %s s is out of range: accepted range is [0, dt] = [0, %s] s (a firing "
                       "commanded at one sample must end by the next)", function,
                    number(v[FLEXSAT_VR_MIN_ON_TIME], a, sizeof a), number(v[FLEXSAT_VR_DT], b, sizeof b));
    return fmi2OK;
}

static void reset_memory(Instance *s) {
    memset(&s->d.m, 0, sizeof s->d.m);
}

static fmi2Status step(Instance *s, double t, double h) {
    char a[40], b[40];
    const double dt = s->d.v[FLEXSAT_VR_DT];
    Evaluation e;
    if (fabs(h - dt) > STEP_TOLERANCE * dt)
        return fail(s, "fmi2DoStep: communicationStepSize = %s s must equal the thruster's sample time dt = %s s: "
                       "each fmi2DoStep advances exactly one sample", number(h, a, sizeof a), number(dt, b, sizeof b));
    e = evaluate(&s->d);
    if (!(is_finite(e.next.filter) && is_finite(e.next.on_for) && is_finite(e.next.impulse)))
        return refuse(s, "fmi2DoStep: the actuator state overflows from t = %s s (step not taken, the instance is "
                         "unchanged)", number(t, a, sizeof a));
    s->d.m = e.next;
    return fmi2OK;
}

#include "flexsat_native_cs_api.h"
