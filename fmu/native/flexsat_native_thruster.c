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

typedef struct {
    unsigned magic;
    Dynamic d;
} SavedState;

typedef struct {
    unsigned magic;
    char *name;
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocate;
    fmi2CallbackFreeMemory release;
    fmi2ComponentEnvironment environment;
    int logging_on, log_errors, log_warnings, log_calls;
    Dynamic d;
} Instance;

/* -- logging ------------------------------------------------------------------------------------ */

/* `text` with '%' and '#' doubled: the logger treats the message as a format string. */
static void escape(const char *text, char *out, size_t size) {
    size_t n = 0;
    for (; *text && n + 3 < size; text++) {
        if (*text == '%' || *text == '#') out[n++] = *text;
        out[n++] = *text;
    }
    out[n] = '\0';
}

static void emit(fmi2CallbackLogger logger, fmi2ComponentEnvironment environment, const char *name,
                 fmi2Status status, const char *category, const char *format, va_list args) {
    char text[MESSAGE_SIZE];
    char escaped[2 * MESSAGE_SIZE];
    if (!logger) return;
    vsnprintf(text, sizeof text, format, args);
    escape(text, escaped, sizeof escaped);
    logger(environment, name ? name : "", status, category, escaped);
}

static void log_call(Instance *s, const char *format, ...) {
    va_list args;
    if (!s->logging_on || !s->log_calls) return;
    va_start(args, format);
    emit(s->logger, s->environment, s->name, fmi2OK, "logCalls", format, args);
    va_end(args);
}

/* Log an error, enter the error state, return fmi2Error. */
static fmi2Status fail(Instance *s, const char *format, ...) {
    va_list args;
    s->d.mode = MODE_ERROR;
    if (s->log_errors) {
        va_start(args, format);
        emit(s->logger, s->environment, s->name, fmi2Error, "logStatusError", format, args);
        va_end(args);
    }
    return fmi2Error;
}

/* Log an error and return fmi2Error, the instance left as it was (an overflow the importer can avoid). */
static fmi2Status refuse(Instance *s, const char *format, ...) {
    va_list args;
    if (s->log_errors) {
        va_start(args, format);
        emit(s->logger, s->environment, s->name, fmi2Error, "logStatusError", format, args);
        va_end(args);
    }
    return fmi2Error;
}

static fmi2Status warn(Instance *s, const char *format, ...) {
    va_list args;
    if (s->log_warnings) {
        va_start(args, format);
        emit(s->logger, s->environment, s->name, fmi2Warning, "logStatusWarning", format, args);
        va_end(args);
    }
    return fmi2Warning;
}

/* A double, shortest of %.15g / %.17g that reads back exactly. */
static const char *number(double value, char *buffer, size_t size) {
    snprintf(buffer, size, "%.15g", value);
    if (value == value && strtod(buffer, NULL) != value) snprintf(buffer, size, "%.17g", value);
    return buffer;
}

static int is_finite(double value) {
    return isfinite(value) != 0;
}

static const char *mode_name(int mode) {
    switch (mode) {
    case MODE_INSTANTIATED: return "instantiated";
    case MODE_INITIALIZATION: return "initialization mode";
    case MODE_STEP_COMPLETE: return "step complete";
    case MODE_TERMINATED: return "terminated";
    case MODE_ERROR: return "error state (after an earlier fmi2Error: only fmi2Get*, FMU states, "
                            "fmi2Reset and fmi2FreeInstance are allowed)";
    default: return "unknown";
    }
}

static Instance *instance_of(fmi2Component c) {
    Instance *s = (Instance *)c;
    if (!s || s->magic != INSTANCE_MAGIC) return NULL;
    return s;
}

static int allowed(Instance *s, const char *function, int modes) {
    if (s->d.mode & modes) return 1;
    fail(s, "%s: not allowed in %s (illegal call sequence)", function, mode_name(s->d.mode));
    return 0;
}

#define GET_INSTANCE(function, modes)                      \
    Instance *s = instance_of(c);                          \
    if (!s) return fmi2Error;                              \
    log_call(s, "%s", function);                           \
    if (!allowed(s, function, modes)) return fmi2Error;

#define NOT_NULL(pointer, function, what)                                          \
    if (!(pointer)) return fail(s, "%s: %s must not be NULL", function, what);

/* The accepted range of variable `k` as text, e.g. "(0, inf)". */
static const char *range_text(int k, char *buffer, size_t size) {
    const VariableInfo *v = &flexsat_variables[k];
    char a[40], b[40];
    snprintf(buffer, size, "%s%s, %s%s", v->has_low && !v->low_open ? "[" : "(",
             v->has_low ? number(v->low, a, sizeof a) : "-inf", v->has_high ? number(v->high, b, sizeof b) : "inf",
             v->has_high && !v->high_open ? "]" : ")");
    return buffer;
}

/* Is `value` finite and in the range of variable `k`? */
static int in_range(int k, double value) {
    const VariableInfo *v = &flexsat_variables[k];
    if (!is_finite(value)) return 0;
    if (v->has_low && (v->low_open ? !(value > v->low) : !(value >= v->low))) return 0;
    if (v->has_high && (v->high_open ? !(value < v->high) : !(value <= v->high))) return 0;
    return 1;
}

/* The variable of value reference `vr` and type `type`, or -1. */
static int variable_of(fmi2ValueReference vr, int type) {
    if (vr >= (fmi2ValueReference)NV || flexsat_variables[vr].type != type) return -1;
    return (int)vr;
}

static void set_start_values(Instance *s) {
    int k;
    s->d.time = 0.0;
    for (k = 0; k < NV; k++) s->d.v[k] = flexsat_variables[k].start;
    memset(&s->d.m, 0, sizeof s->d.m);
}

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

/* ============ the FMI 2.0 functions (the same text as in flexsat_native_controller.c) ================ */

const char *fmi2GetTypesPlatform(void) {
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void) {
    return fmi2Version;
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    size_t k;
    int errors, warnings, calls, unknown = 0;
    GET_INSTANCE("fmi2SetDebugLogging", MODE_ANY)
    if (nCategories > 0 && !categories) return fail(s, "fmi2SetDebugLogging: categories must not be NULL");
    if (nCategories == 0) {
        s->logging_on = s->log_calls = loggingOn ? 1 : 0;
        s->log_errors = s->log_warnings = 1;
        return fmi2OK;
    }
    errors = s->log_errors;
    warnings = s->log_warnings;
    calls = s->log_calls;
    for (k = 0; k < nCategories; k++) {
        const char *name = categories[k];
        if (!name) return fail(s, "fmi2SetDebugLogging: categories[%u] is NULL", (unsigned)k);
        if (strcmp(name, "logStatusError") == 0) errors = loggingOn ? 1 : 0;
        else if (strcmp(name, "logStatusWarning") == 0) warnings = loggingOn ? 1 : 0;
        else if (strcmp(name, "logCalls") == 0) calls = loggingOn ? 1 : 0;
        else if (strcmp(name, "logAll") == 0) errors = warnings = calls = loggingOn ? 1 : 0;
        else unknown = 1;
    }
    s->log_errors = errors;
    s->log_warnings = warnings;
    s->log_calls = calls;
    if (loggingOn) s->logging_on = 1;
    if (unknown) {
        for (k = 0; k < nCategories; k++) {
            const char *name = categories[k];
            if (strcmp(name, "logStatusError") && strcmp(name, "logStatusWarning") && strcmp(name, "logCalls")
                    && strcmp(name, "logAll"))
                warn(s, "fmi2SetDebugLogging: unknown log category \"%s\" ignored (known: logStatusError, "
                        "logStatusWarning, logCalls, logAll)", name);
        }
        return fmi2Warning;
    }
    return fmi2OK;
}

static void instantiate_error(const fmi2CallbackFunctions *functions, fmi2String instanceName,
                              const char *format, ...) {
    va_list args;
    if (!functions || !functions->logger) return;
    va_start(args, format);
    emit(functions->logger, functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
         format, args);
    va_end(args);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *s;
    size_t length;
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions) return NULL;
    if (!functions->allocateMemory || !functions->freeMemory) {
        instantiate_error(functions, instanceName, "fmi2Instantiate: the callback functions allocateMemory "
                          "and freeMemory must not be NULL");
        return NULL;
    }
    if (!instanceName || !instanceName[0]) {
        instantiate_error(functions, instanceName, "fmi2Instantiate: instanceName must be a non-empty string");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        instantiate_error(functions, instanceName, "fmi2Instantiate: fmuType = %d: this FMU is Co-Simulation "
                          "only (fmi2CoSimulation = 1)", (int)fmuType);
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, FLEXSAT_GUID) != 0) {
        instantiate_error(functions, instanceName, "fmi2Instantiate: fmuGUID \"%s\" does not match this "
                          "FMU's guid \"%s\" (a modelDescription.xml of another FMU?)",
                          fmuGUID ? fmuGUID : "(NULL)", FLEXSAT_GUID);
        return NULL;
    }
    s = (Instance *)functions->allocateMemory(1, sizeof(Instance));
    if (!s) {
        instantiate_error(functions, instanceName, "fmi2Instantiate: out of memory");
        return NULL;
    }
    length = strlen(instanceName);
    s->name = (char *)functions->allocateMemory(length + 1, 1);
    if (!s->name) {
        functions->freeMemory(s);
        instantiate_error(functions, instanceName, "fmi2Instantiate: out of memory");
        return NULL;
    }
    memcpy(s->name, instanceName, length + 1);
    s->magic = INSTANCE_MAGIC;
    s->logger = functions->logger;
    s->allocate = functions->allocateMemory;
    s->release = functions->freeMemory;
    s->environment = functions->componentEnvironment;
    s->logging_on = s->log_calls = loggingOn ? 1 : 0;
    s->log_errors = s->log_warnings = 1;
    set_start_values(s);
    s->d.mode = MODE_INSTANTIATED;
    log_call(s, "fmi2Instantiate: Co-Simulation instance of %s", FLEXSAT_MODEL_IDENTIFIER);
    return s;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *s = instance_of(c);
    fmi2CallbackFreeMemory release;
    if (!s) return;
    log_call(s, "fmi2FreeInstance");
    release = s->release;
    s->magic = FREED_MAGIC;
    release(s->name);
    release(s);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    char a[40], b[40];
    GET_INSTANCE("fmi2SetupExperiment", MODE_INSTANTIATED)
    if (toleranceDefined && !(is_finite(tolerance) && tolerance > 0))
        return fail(s, "fmi2SetupExperiment: tolerance = %s must be a finite number > 0",
                    number(tolerance, a, sizeof a));
    if (!is_finite(startTime))
        return fail(s, "fmi2SetupExperiment: startTime = %s must be a finite number", number(startTime, a, sizeof a));
    if (stopTimeDefined && !(is_finite(stopTime) && stopTime >= startTime))
        return fail(s, "fmi2SetupExperiment: stopTime = %s must be a finite number >= startTime = %s",
                    number(stopTime, a, sizeof a), number(startTime, b, sizeof b));
    s->d.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    GET_INSTANCE("fmi2EnterInitializationMode", MODE_INSTANTIATED)
    s->d.mode = MODE_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    char a[40], r[100];
    int k;
    GET_INSTANCE("fmi2ExitInitializationMode", MODE_INITIALIZATION)
    /* fmi2SetReal never takes a bad value; checked again for a state set by fmi2SetFMUstate */
    for (k = 0; k < NV; k++)
        if (flexsat_variables[k].kind == KIND_PARAMETER && !in_range(k, s->d.v[k]))
            return fail(s, "fmi2ExitInitializationMode: %s = %s is out of range: accepted range is %s%s",
                        flexsat_variables[k].name, number(s->d.v[k], a, sizeof a), range_text(k, r, sizeof r),
                        flexsat_variables[k].note);
    if (check_parameters(s, "fmi2ExitInitializationMode") != fmi2OK) return fmi2Error;
    reset_memory(s);
    s->d.mode = MODE_STEP_COMPLETE;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    GET_INSTANCE("fmi2Terminate", MODE_STEP_COMPLETE)
    s->d.mode = MODE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    GET_INSTANCE("fmi2Reset", MODE_ANY)
    set_start_values(s);
    s->d.mode = MODE_INSTANTIATED;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    size_t n;
    int k;
    char a[40];
    GET_INSTANCE("fmi2GetReal", MODE_READABLE)
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2GetReal", "vr[]")
    NOT_NULL(value, "fmi2GetReal", "value[]")
    for (n = 0; n < nvr; n++) {
        k = variable_of(vr[n], TYPE_REAL);
        if (k < 0)
            return fail(s, "fmi2GetReal: vr[%u] = %u is not the value reference of a Real variable",
                        (unsigned)n, (unsigned)vr[n]);
        if (flexsat_variables[k].kind == KIND_OUTPUT || flexsat_variables[k].kind == KIND_CALCULATED) {
            if (compute(s, k, &value[n]))
                return refuse(s, "fmi2GetReal: %s = %s is not finite (overflow: the inputs or parameters are too "
                                 "large); the instance is unchanged", flexsat_variables[k].name,
                              number(value[n], a, sizeof a));
        } else {
            value[n] = s->d.v[k];
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    size_t n;
    int k;
    double real;
    GET_INSTANCE("fmi2GetInteger", MODE_READABLE)
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2GetInteger", "vr[]")
    NOT_NULL(value, "fmi2GetInteger", "value[]")
    for (n = 0; n < nvr; n++) {
        k = variable_of(vr[n], TYPE_INTEGER);
        if (k < 0)
            return fail(s, "fmi2GetInteger: vr[%u] = %u is not the value reference of an Integer variable",
                        (unsigned)n, (unsigned)vr[n]);
        if (flexsat_variables[k].kind == KIND_OUTPUT) {
            compute(s, k, &real);
            value[n] = (fmi2Integer)real;
        } else {
            value[n] = (fmi2Integer)s->d.v[k];
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    GET_INSTANCE("fmi2GetBoolean", MODE_READABLE)
    (void)value;
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2GetBoolean", "vr[]")
    return fail(s, "fmi2GetBoolean: vr[0] = %u: this FMU has no Boolean variables", (unsigned)vr[0]);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    GET_INSTANCE("fmi2GetString", MODE_READABLE)
    (void)value;
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2GetString", "vr[]")
    return fail(s, "fmi2GetString: vr[0] = %u: this FMU has no String variables", (unsigned)vr[0]);
}

/* Can variable `k` be set now?  Parameters (fixed): before and during initialization; inputs: until
 * terminated.  NULL if it can, else why not. */
static const char *not_settable(const Instance *s, int k) {
    const int kind = flexsat_variables[k].kind;
    if (kind == KIND_OUTPUT) return "an output";
    if (kind == KIND_CALCULATED) return "a calculated parameter";
    if (kind == KIND_PARAMETER && !(s->d.mode & (MODE_INSTANTIATED | MODE_INITIALIZATION)))
        return "a fixed parameter (set before or during initialization only)";
    return NULL;
}

/* Every value is checked before one is taken: a refused call changes nothing. */
static fmi2Status set_values(Instance *s, const char *function, int type, const fmi2ValueReference vr[],
                             size_t nvr, const double value[]) {
    size_t n;
    int k;
    char a[40], r[100];
    const char *why;
    for (n = 0; n < nvr; n++) {
        k = variable_of(vr[n], type);
        if (k < 0)
            return fail(s, "%s: vr[%u] = %u is not the value reference of %s variable", function, (unsigned)n,
                        (unsigned)vr[n], type == TYPE_REAL ? "a Real" : "an Integer");
        why = not_settable(s, k);
        if (why) return fail(s, "%s: %s is %s: it cannot be set in %s", function, flexsat_variables[k].name, why,
                             mode_name(s->d.mode));
        if (!in_range(k, value[n]))
            return fail(s, "%s: %s = %s is out of range: accepted range is %s%s (value not taken)", function,
                        flexsat_variables[k].name, number(value[n], a, sizeof a), range_text(k, r, sizeof r),
                        flexsat_variables[k].note);
    }
    for (n = 0; n < nvr; n++) s->d.v[vr[n]] = value[n];
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    GET_INSTANCE("fmi2SetReal", MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP_COMPLETE)
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2SetReal", "vr[]")
    NOT_NULL(value, "fmi2SetReal", "value[]")
    return set_values(s, "fmi2SetReal", TYPE_REAL, vr, nvr, value);
}

#define MAX_INTEGERS_PER_CALL 64

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    double real[MAX_INTEGERS_PER_CALL];
    size_t n;
    GET_INSTANCE("fmi2SetInteger", MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP_COMPLETE)
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2SetInteger", "vr[]")
    NOT_NULL(value, "fmi2SetInteger", "value[]")
    if (nvr > MAX_INTEGERS_PER_CALL)
        return fail(s, "fmi2SetInteger: nvr = %u: at most %d values per call", (unsigned)nvr, MAX_INTEGERS_PER_CALL);
    for (n = 0; n < nvr; n++) real[n] = (double)value[n];
    return set_values(s, "fmi2SetInteger", TYPE_INTEGER, vr, nvr, real);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    GET_INSTANCE("fmi2SetBoolean", MODE_ANY & ~MODE_ERROR)
    (void)value;
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2SetBoolean", "vr[]")
    return fail(s, "fmi2SetBoolean: vr[0] = %u: this FMU has no Boolean variables", (unsigned)vr[0]);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    GET_INSTANCE("fmi2SetString", MODE_ANY & ~MODE_ERROR)
    (void)value;
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2SetString", "vr[]")
    return fail(s, "fmi2SetString: vr[0] = %u: this FMU has no String variables", (unsigned)vr[0]);
}

/* -- FMU states: a copy of the evolving data (the importer's memory); not serializable ------------ */

static SavedState *saved_of(fmi2FMUstate state) {
    SavedState *saved = (SavedState *)state;
    return saved && saved->magic == STATE_MAGIC ? saved : NULL;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    SavedState *saved;
    GET_INSTANCE("fmi2GetFMUstate", MODE_ANY)
    NOT_NULL(FMUstate, "fmi2GetFMUstate", "FMUstate")
    saved = saved_of(*FMUstate);
    if (!saved) {
        saved = (SavedState *)s->allocate(1, sizeof(SavedState));
        if (!saved) return fail(s, "fmi2GetFMUstate: out of memory");
        saved->magic = STATE_MAGIC;
    }
    saved->d = s->d;
    *FMUstate = saved;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    SavedState *saved;
    GET_INSTANCE("fmi2SetFMUstate", MODE_ANY)
    saved = saved_of(FMUstate);
    if (!saved) return fail(s, "fmi2SetFMUstate: FMUstate is not a state of this FMU (NULL or freed)");
    s->d = saved->d;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    SavedState *saved;
    GET_INSTANCE("fmi2FreeFMUstate", MODE_ANY)
    NOT_NULL(FMUstate, "fmi2FreeFMUstate", "FMUstate")
    if (!*FMUstate) return fmi2OK;
    saved = saved_of(*FMUstate);
    if (!saved) return fail(s, "fmi2FreeFMUstate: FMUstate is not a state of this FMU");
    saved->magic = FREED_MAGIC;
    s->release(saved);
    *FMUstate = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    GET_INSTANCE("fmi2SerializedFMUstateSize", MODE_ANY)
    (void)FMUstate; (void)size;
    return fail(s, "fmi2SerializedFMUstateSize: not supported (canSerializeFMUstate = false)");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    GET_INSTANCE("fmi2SerializeFMUstate", MODE_ANY)
    (void)FMUstate; (void)serializedState; (void)size;
    return fail(s, "fmi2SerializeFMUstate: not supported (canSerializeFMUstate = false)");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    GET_INSTANCE("fmi2DeSerializeFMUstate", MODE_ANY)
    (void)serializedState; (void)size; (void)FMUstate;
    return fail(s, "fmi2DeSerializeFMUstate: not supported (canSerializeFMUstate = false)");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    GET_INSTANCE("fmi2GetDirectionalDerivative", MODE_ANY)
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return fail(s, "fmi2GetDirectionalDerivative: not provided by this FMU (providesDirectionalDerivative = "
                   "false)");
}

/* -- Co-Simulation ------------------------------------------------------------------------------------ */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    GET_INSTANCE("fmi2SetRealInputDerivatives", MODE_ANY)
    (void)vr; (void)order; (void)value;
    if (nvr == 0) return fmi2OK;
    return fail(s, "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs = false: inputs are "
                   "held over each step)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    GET_INSTANCE("fmi2GetRealOutputDerivatives", MODE_ANY)
    (void)vr; (void)order; (void)value;
    if (nvr == 0) return fmi2OK;
    return fail(s, "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder = 0)");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    char a[40], b[40];
    const double h = communicationStepSize, t = currentCommunicationPoint;
    GET_INSTANCE("fmi2DoStep", MODE_STEP_COMPLETE)
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!(is_finite(h) && h > 0))
        return fail(s, "fmi2DoStep: communicationStepSize = %s must be a finite number > 0", number(h, a, sizeof a));
    if (!is_finite(t))
        return fail(s, "fmi2DoStep: currentCommunicationPoint = %s must be a finite number", number(t, a, sizeof a));
    if (!is_finite(t + h))
        return refuse(s, "fmi2DoStep: currentCommunicationPoint + communicationStepSize = %s + %s is not finite "
                         "(overflow); step refused, the instance is unchanged", number(t, a, sizeof a),
                      number(h, b, sizeof b));
    if (step(s, t, h) != fmi2OK) return fmi2Error;
    s->d.time = t + h;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    GET_INSTANCE("fmi2CancelStep", MODE_ANY)
    return fail(s, "fmi2CancelStep: fmi2DoStep never returns fmi2Pending here: there is no step to cancel");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Status *value) {
    GET_INSTANCE("fmi2GetStatus", MODE_ANY)
    (void)kind; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real *value) {
    GET_INSTANCE("fmi2GetRealStatus", MODE_STEP_COMPLETE | MODE_TERMINATED)
    NOT_NULL(value, "fmi2GetRealStatus", "value")
    if (kind != fmi2LastSuccessfulTime) return fmi2Discard;
    *value = s->d.time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Integer *value) {
    GET_INSTANCE("fmi2GetIntegerStatus", MODE_ANY)
    (void)kind; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Boolean *value) {
    GET_INSTANCE("fmi2GetBooleanStatus", MODE_STEP_COMPLETE | MODE_TERMINATED)
    NOT_NULL(value, "fmi2GetBooleanStatus", "value")
    if (kind != fmi2Terminated) return fmi2Discard;
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind kind, fmi2String *value) {
    GET_INSTANCE("fmi2GetStringStatus", MODE_ANY)
    (void)kind; (void)value;
    return fmi2Discard;
}
