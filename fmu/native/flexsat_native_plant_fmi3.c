/*
 * flexsat native plant FMU: FMI 3.0 Model Exchange and Co-Simulation in C.
 *
 * The same model as flexsat_native_plant.c (the FMI 2.0 build), from the same generated header
 * modal_data.h: the truncated modal model of statespace.plant, states in pairs (q_j, dq_j),
 *
 *     d/dt [q_j, dq_j] = [[0, 1], [-w_j^2, -2 zeta w_j]] [q_j, dq_j] + [0, b_j . u],   y = C x,
 *
 * rigid-body blocks (w_j = 0, undamped) first; n_modes (Int32, fixed, 0 .. N) keeps the rigid-body
 * blocks and the first n_modes flexible ones, the dropped blocks' states held at 0.
 *
 * - Model Exchange: fmi3GetContinuousStateDerivatives returns the modal ODE above.
 * - Co-Simulation (no event mode, no intermediate update, never an early return): fmi3DoStep steps
 *   every block exactly with the input held over the step, in closed form for any step size.
 *
 * The Co-Simulation arithmetic is that of the FMI 2.0 build operation for operation (the same
 * formulas of the zero-order hold, the same order of the sums), so both builds give the same doubles;
 * tests/test_native_fmi3.py compares them bit for bit, which is what keeps the two files in step.
 * (The FMI 2.0 file's vectorised loops are rewritten here as plain loops: its comments show that the
 * order of every sum, and so every rounding, is that of these loops.)
 *
 * FMI 3.0 differences from the 2.0 build: no memory callbacks (calloc/free), the logger takes no
 * instance name and no format string, the independent variable "time" has a value reference of its
 * own (FLEXSAT_VR_DERIVATIVE0 + number of states: after every variable of the 2.0 build, whose value
 * references are kept), n_modes is an Int32, every get/set takes nValues (one per value reference:
 * every variable is a scalar).
 *
 * Robustness: every function checks its instance, its arguments and the calling sequence (FMI 3.0
 * state machine); a failure is logged (naming the function, the variable and the value) and returns
 * fmi3Error, after which the instance is in its error state (only fmi3Get*, FMU state functions,
 * fmi3Reset and fmi3FreeInstance are then allowed).  A refused value is not taken.  A result that
 * would overflow (a step too large for the zero-order hold, states that would not be finite, an
 * output or derivative that is not finite) is fmi3Error with a message, and the instance is left as
 * it was (not the error state), so that the importer can retry with a smaller step.  Every function
 * of the standard is exported; those this FMU does not provide (clocks, configuration mode,
 * directional and adjoint derivatives, scheduled execution, types it has no variables of) return
 * fmi3Error with a logged message, or fmi3OK for an empty request (nValueReferences = 0).
 *
 * Calling sequence: instantiated -> initialization mode -> event mode <-> continuous-time mode
 * (Model Exchange) or step mode (Co-Simulation) -> terminated; fmi3Reset returns to instantiated.
 *
 * Build a binary FMU:  cc -std=c99 -O2 -shared -fPIC -fvisibility=hidden flexsat_native_plant_fmi3.c -lm
 * For static linking define FMI3_FUNCTION_PREFIX (the standard header's rule), e.g. <modelIdentifier>_.
 */

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "modal_data.h"

#define NB FLEXSAT_N_BLOCKS
#define NX FLEXSAT_N_STATES
#define NU FLEXSAT_N_INPUTS
#define NY FLEXSAT_N_OUTPUTS
#define NC FLEXSAT_N_REAL_CONSTANTS
#define VR_TIME (FLEXSAT_VR_DERIVATIVE0 + (unsigned)NX)
#define TEXT_(x) #x
#define TEXT(x) TEXT_(x)

#define INSTANCE_MAGIC 0x464c5833u  /* "FLX3" */
#define STATE_MAGIC 0x464c5834u
#define FREED_MAGIC 0xdeadf1e5u
#define MESSAGE_SIZE 640

#define SERIAL_MAGIC "FLXNAT3"      /* 8 bytes with its NUL: not readable as a 2.0 build's state */
#define SERIAL_VERSION 1u
#define SERIAL_BYTE_ORDER 0x01020304u
#define SERIAL_GUID_SIZE 48
#define SERIAL_HEADER_SIZE (8 + 7 * 4 + SERIAL_GUID_SIZE)
#define SERIAL_SIZE (SERIAL_HEADER_SIZE + 8 * (2 + NU + NX))

enum {
    MODE_INSTANTIATED = 1 << 0,
    MODE_INITIALIZATION = 1 << 1,
    MODE_EVENT = 1 << 2,          /* Model Exchange */
    MODE_CONTINUOUS = 1 << 3,     /* Model Exchange */
    MODE_STEP = 1 << 4,           /* Co-Simulation */
    MODE_TERMINATED = 1 << 5,
    MODE_ERROR = 1 << 6
};
#define MODE_ANY (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS | MODE_STEP \
                  | MODE_TERMINATED | MODE_ERROR)
#define MODE_ME_READABLE (MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS | MODE_TERMINATED | MODE_ERROR)
#define MODE_READABLE (MODE_ME_READABLE | MODE_STEP)

enum { TYPE_ME = 0, TYPE_CS = 1 };

typedef struct {
    int mode;
    int n_modes;
    double time;
    double zeta;
    double u[NU];
    double x[NX];           /* q_0, dq_0, q_1, dq_1, ... */
} Dynamic;

typedef struct {
    unsigned magic;
    int type;
    Dynamic d;
} SavedState;

typedef struct {
    unsigned magic;
    int type;
    char *name;
    fmi3LogMessageCallback logger;
    fmi3InstanceEnvironment environment;
    int logging_on, log_errors, log_warnings, log_calls;
    Dynamic d;
    /* exact zero-order hold of the last step size, zeta and n_modes */
    int cache_valid;
    double cache_h, cache_zeta;
    int cache_n_modes;
    double phi11[NB], phi12[NB], phi21[NB], phi22[NB];
    double gamma_b_q[NU][NB], gamma_b_v[NU][NB];
    double x_next[NX];
} Instance;

/* -- logging ------------------------------------------------------------------------ */

static void emit(Instance *s, fmi3Status status, const char *category, const char *format, va_list args) {
    char text[MESSAGE_SIZE];
    if (!s->logger) return;
    vsnprintf(text, sizeof text, format, args);
    s->logger(s->environment, status, category, text);
}

static void log_call(Instance *s, const char *function) {
    if (s->logging_on && s->log_calls && s->logger) s->logger(s->environment, fmi3OK, "logCalls", function);
}

/* Log an error, enter the error state, return fmi3Error. */
static fmi3Status fail(Instance *s, const char *format, ...) {
    va_list args;
    s->d.mode = MODE_ERROR;
    if (s->log_errors) {
        va_start(args, format);
        emit(s, fmi3Error, "logStatusError", format, args);
        va_end(args);
    }
    return fmi3Error;
}

/* Log an error, return fmi3Error, leave the instance as it was: a result that would overflow. */
static fmi3Status refuse(Instance *s, const char *format, ...) {
    va_list args;
    if (s->log_errors) {
        va_start(args, format);
        emit(s, fmi3Error, "logStatusError", format, args);
        va_end(args);
    }
    return fmi3Error;
}

static void warn(Instance *s, const char *format, ...) {
    va_list args;
    if (s->log_warnings) {
        va_start(args, format);
        emit(s, fmi3Warning, "logStatusWarning", format, args);
        va_end(args);
    }
}

/* A double, the shortest of %.15g / %.17g that reads back exactly. */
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
    case MODE_EVENT: return "event mode";
    case MODE_CONTINUOUS: return "continuous-time mode";
    case MODE_STEP: return "step mode";
    case MODE_TERMINATED: return "terminated";
    case MODE_ERROR: return "error state (after an earlier fmi3Error: only fmi3Get*, FMU states, "
                            "fmi3Reset and fmi3FreeInstance are allowed)";
    default: return "unknown";
    }
}

static const char *type_name(int type) {
    return type == TYPE_ME ? "Model Exchange" : "Co-Simulation";
}

static Instance *instance_of(fmi3Instance c) {
    Instance *s = (Instance *)c;
    if (!s || s->magic != INSTANCE_MAGIC) return NULL;
    return s;
}

static int allowed(Instance *s, const char *function, int modes) {
    if (s->d.mode & modes) return 1;
    fail(s, "%s: not allowed in %s (illegal call sequence)", function, mode_name(s->d.mode));
    return 0;
}

static int require_type(Instance *s, const char *function, int type) {
    if (s->type == type) return 1;
    fail(s, "%s is a %s function; this instance was instantiated for %s", function, type_name(type),
         type_name(s->type));
    return 0;
}

#define GET_INSTANCE(function, modes)                      \
    Instance *s = instance_of(instance);                   \
    if (!s) return fmi3Error;                              \
    log_call(s, function);                                 \
    if (!allowed(s, function, modes)) return fmi3Error;

#define GET_TYPED_INSTANCE(function, type, modes)                                    \
    Instance *s = instance_of(instance);                                             \
    if (!s) return fmi3Error;                                                        \
    log_call(s, function);                                                           \
    if (!require_type(s, function, type) || !allowed(s, function, modes)) return fmi3Error;

#define NOT_NULL(pointer, function, what)                                          \
    if (!(pointer)) return fail(s, "%s: %s must not be NULL", function, what);

/* every variable is a scalar: one value per value reference */
#define SCALARS(function)                                                                          \
    if (nValues != nValueReferences)                                                               \
        return fail(s, "%s: nValues = %u, expected nValueReferences = %u (every variable of this FMU " \
                       "is a scalar)", function, (unsigned)nValues, (unsigned)nValueReferences);

/* -- the model ---------------------------------------------------------------------- */

static int kept_blocks(const Dynamic *d) {
    return FLEXSAT_N_RIGID + d->n_modes;
}

static void set_start_values(Instance *s) {
    int k;
    s->d.time = 0.0;
    s->d.n_modes = FLEXSAT_N_FLEXIBLE;
    s->d.zeta = FLEXSAT_ZETA_DEFAULT;
    for (k = 0; k < NU; k++) s->d.u[k] = 0.0;
    for (k = 0; k < NX; k++) s->d.x[k] = 0.0;
    s->cache_valid = 0;
}

static int zeta_in_range(double zeta) {
    return is_finite(zeta) && zeta >= 0.0 && zeta < 1.0;
}

/* y_k = 0, then += C[k][2j] q_j + C[k][2j + 1] dq_j for j = 0, 1, ...: the FMI 2.0 build's order */
static double output(const Instance *s, int k) {
    double y = 0.0;
    int j, kept = kept_blocks(&s->d);
    for (j = 0; j < kept; j++)
        y += flexsat_c_position[k][j] * s->d.x[2 * j] + flexsat_c_velocity[k][j] * s->d.x[2 * j + 1];
    return y;
}

static double generalized_force(const Instance *s, int j) {
    double f = 0.0;
    int i;
    for (i = 0; i < NU; i++) f += flexsat_b[j][i] * s->d.u[i];
    return f;
}

static double derivative(const Instance *s, int k) {
    int j = k / 2;
    double q = s->d.x[2 * j], v = s->d.x[2 * j + 1];
    double damping;
    if (j >= kept_blocks(&s->d)) return 0.0;
    if (k % 2 == 0) return v;
    damping = flexsat_omega[j] == 0.0 ? 0.0 : s->d.zeta;
    return -flexsat_omega_sq[j] * q - 2.0 * damping * flexsat_omega[j] * v + generalized_force(s, j);
}

/* 1 - exp(-a) (1 + a), a >= 0, without cancellation */
static double one_minus_exp_times_one_plus(double a) {
    if (a < 0.1) {
        double s2 = a * a, s3 = s2 * a, s4 = s3 * a, s5 = s4 * a, s6 = s5 * a, s7 = s6 * a;
        return s2 / 2 - s3 / 3 + s4 / 8 - s5 / 30 + s6 / 144 - s7 / 840;
    }
    return -expm1(-a) - a * exp(-a);
}

/* 1 - sin(c)/c without cancellation */
static double one_minus_sinc(double c) {
    if (fabs(c) < 0.1) {
        double s2 = c * c, s4 = s2 * s2, s6 = s4 * s2, s8 = s6 * s2;
        return s2 / 6 - s4 / 120 + s6 / 5040 - s8 / 362880;
    }
    return 1 - sin(c) / c;
}

/* The exact zero-order hold of every kept block for step h (statespace.discretization.zoh_blocks).
 * Returns -1, or the first block whose factors are not finite (the cache is then invalid). */
static int compute_zoh(Instance *s, double h) {
    int j, i, finite, kept = kept_blocks(&s->d);
    for (j = 0; j < NB; j++) {
        double w = flexsat_omega[j];
        double phi[4];
        double gamma_q, gamma_v;
        if (j >= kept) {
            s->phi11[j] = s->phi12[j] = s->phi21[j] = s->phi22[j] = 0.0;
            for (i = 0; i < NU; i++) s->gamma_b_q[i][j] = s->gamma_b_v[i][j] = 0.0;
            continue;
        }
        if (w == 0.0) {
            phi[0] = 1.0; phi[1] = h; phi[2] = 0.0; phi[3] = 1.0;
            gamma_q = h * h / 2;
            gamma_v = h;
        } else {
            double z = s->d.zeta;
            double wd = w * sqrt(1 - z * z);
            double a = z * w * h, cc = wd * h;
            double decay = exp(-a);
            double cosine = cos(cc);
            double sinc = cc == 0.0 ? 1.0 : sin(cc) / cc;
            double half = sin(cc / 2);
            double one_minus_phi11;
            phi[0] = decay * (cosine + a * sinc);
            phi[1] = decay * h * sinc;
            phi[2] = -(w * w) * phi[1];
            phi[3] = decay * (cosine - a * sinc);
            /* 1 - phi11 = [1 - e^-a (1 + a)] + a e^-a (1 - sinc c) + 2 e^-a sin^2(c/2): no cancellation */
            one_minus_phi11 = one_minus_exp_times_one_plus(a) + a * decay * one_minus_sinc(cc)
                              + 2 * decay * (half * half);
            gamma_q = one_minus_phi11 / (w * w);
            gamma_v = phi[1];
        }
        s->phi11[j] = phi[0]; s->phi12[j] = phi[1]; s->phi21[j] = phi[2]; s->phi22[j] = phi[3];
        finite = is_finite(phi[0]) && is_finite(phi[1]) && is_finite(phi[2]) && is_finite(phi[3]);
        for (i = 0; i < NU; i++) {
            s->gamma_b_q[i][j] = gamma_q * flexsat_b[j][i];
            s->gamma_b_v[i][j] = gamma_v * flexsat_b[j][i];
            finite = finite && is_finite(s->gamma_b_q[i][j]) && is_finite(s->gamma_b_v[i][j]);
        }
        if (!finite) {
            s->cache_valid = 0;
            return j;
        }
    }
    s->cache_valid = 1;
    s->cache_h = h;
    s->cache_zeta = s->d.zeta;
    s->cache_n_modes = s->d.n_modes;
    return -1;
}

/* One step into x_next: q' = Phi_11 q + Phi_12 dq, then q' += (Gamma_1 b_j)_i u_i for i = 0, 1, ...
 * (dq' the same).  Returns -1, or the first state that is not finite. */
static int advance(Instance *s) {
    int j, i, k;
    for (j = 0; j < NB; j++) {
        const double q = s->d.x[2 * j], v = s->d.x[2 * j + 1];
        double qn = s->phi11[j] * q + s->phi12[j] * v;
        double vn = s->phi21[j] * q + s->phi22[j] * v;
        for (i = 0; i < NU; i++) {
            qn += s->gamma_b_q[i][j] * s->d.u[i];
            vn += s->gamma_b_v[i][j] * s->d.u[i];
        }
        /* a dropped block: zero factors give +-0; its states are held at +0 */
        s->x_next[2 * j] = j < kept_blocks(&s->d) ? qn : 0.0;
        s->x_next[2 * j + 1] = j < kept_blocks(&s->d) ? vn : 0.0;
    }
    for (k = 0; k < NX; k++)
        if (!is_finite(s->x_next[k])) return k;
    return -1;
}

/* -- value references ---------------------------------------------------------------- */

enum { VAR_NONE, VAR_ZETA, VAR_INPUT, VAR_OUTPUT, VAR_CONSTANT, VAR_STATE, VAR_DERIVATIVE, VAR_TIME };

static int in_range(fmi3ValueReference vr, unsigned first, unsigned count, int *index) {
    if (vr < first || vr >= first + count) return 0;
    *index = (int)(vr - first);
    return 1;
}

static int float_kind(fmi3ValueReference vr, int *index) {
    *index = 0;
    if (vr == FLEXSAT_VR_ZETA) return VAR_ZETA;
    if (vr == VR_TIME) return VAR_TIME;
    if (in_range(vr, FLEXSAT_VR_INPUT0, NU, index)) return VAR_INPUT;
    if (in_range(vr, FLEXSAT_VR_OUTPUT0, NY, index)) return VAR_OUTPUT;
    if (in_range(vr, FLEXSAT_VR_CONSTANT0, NC, index)) return VAR_CONSTANT;
    if (in_range(vr, FLEXSAT_VR_STATE0, NX, index)) return VAR_STATE;
    if (in_range(vr, FLEXSAT_VR_DERIVATIVE0, NX, index)) return VAR_DERIVATIVE;
    *index = -1;
    return VAR_NONE;
}

static const char *float_name(int kind, int index) {
    switch (kind) {
    case VAR_ZETA: return "zeta";
    case VAR_TIME: return "time";
    case VAR_INPUT: return flexsat_input_names[index];
    case VAR_OUTPUT: return flexsat_output_names[index];
    case VAR_CONSTANT: return flexsat_constant_names[index];
    case VAR_STATE: return flexsat_state_names[index];
    case VAR_DERIVATIVE: return flexsat_derivative_names[index];
    default: return "?";
    }
}

/* -- version, logging ------------------------------------------------------------------ */

const char *fmi3GetVersion(void) {
    return fmi3Version;
}

static int known_category(const char *name) {
    return !strcmp(name, "logStatusError") || !strcmp(name, "logStatusWarning") || !strcmp(name, "logCalls")
           || !strcmp(name, "logAll");
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    size_t k;
    int on = loggingOn ? 1 : 0, errors, warnings, calls, unknown = 0;
    GET_INSTANCE("fmi3SetDebugLogging", MODE_ANY)
    if (nCategories == 0) {
        s->logging_on = on;
        s->log_calls = on;
        s->log_errors = s->log_warnings = 1;
        return fmi3OK;
    }
    NOT_NULL(categories, "fmi3SetDebugLogging", "categories")
    for (k = 0; k < nCategories; k++)
        if (!categories[k]) return fail(s, "fmi3SetDebugLogging: categories[%u] is NULL", (unsigned)k);
    errors = s->log_errors; warnings = s->log_warnings; calls = s->log_calls;
    for (k = 0; k < nCategories; k++) {
        const char *name = categories[k];
        if (!strcmp(name, "logStatusError")) errors = on;
        else if (!strcmp(name, "logStatusWarning")) warnings = on;
        else if (!strcmp(name, "logCalls")) calls = on;
        else if (!strcmp(name, "logAll")) errors = warnings = calls = on;
        else unknown = 1;
    }
    s->log_errors = errors; s->log_warnings = warnings; s->log_calls = calls;
    if (on) s->logging_on = 1;
    if (!unknown) return fmi3OK;
    for (k = 0; k < nCategories; k++)
        if (!known_category(categories[k]))
            warn(s, "fmi3SetDebugLogging: unknown log category \"%s\" ignored (known: logStatusError, "
                    "logStatusWarning, logCalls, logAll)", categories[k]);
    return fmi3Warning;
}

/* -- creation and destruction ------------------------------------------------------------ */

static void instantiate_error(fmi3LogMessageCallback logger, fmi3InstanceEnvironment environment,
                              const char *format, ...) {
    char text[MESSAGE_SIZE];
    va_list args;
    if (!logger) return;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    logger(environment, fmi3Error, "logStatusError", text);
}

static Instance *instantiate(const char *function, int type, fmi3String instanceName, fmi3String token,
                             fmi3Boolean loggingOn, fmi3InstanceEnvironment environment,
                             fmi3LogMessageCallback logger) {
    Instance *s;
    size_t length;
    if (!instanceName || !instanceName[0]) {
        instantiate_error(logger, environment, "%s: instanceName must be a non-empty string", function);
        return NULL;
    }
    if (!token || strcmp(token, FLEXSAT_GUID) != 0) {
        instantiate_error(logger, environment, "%s: instantiationToken \"%s\" does not match this FMU's "
                          "\"%s\" (a modelDescription.xml of another FMU?)", function, token ? token : "(NULL)",
                          FLEXSAT_GUID);
        return NULL;
    }
    s = (Instance *)calloc(1, sizeof(Instance));
    length = strlen(instanceName);
    if (s) s->name = (char *)malloc(length + 1);
    if (!s || !s->name) {
        free(s);
        instantiate_error(logger, environment, "%s: out of memory", function);
        return NULL;
    }
    memcpy(s->name, instanceName, length + 1);
    s->magic = INSTANCE_MAGIC;
    s->type = type;
    s->logger = logger;
    s->environment = environment;
    s->logging_on = s->log_calls = loggingOn ? 1 : 0;
    s->log_errors = s->log_warnings = 1;
    set_start_values(s);
    s->d.mode = MODE_INSTANTIATED;
    log_call(s, function);
    return s;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)resourcePath; (void)visible;
    return instantiate("fmi3InstantiateModelExchange", TYPE_ME, instanceName, instantiationToken, loggingOn,
                       instanceEnvironment, logMessage);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)resourcePath; (void)visible; (void)requiredIntermediateVariables; (void)intermediateUpdate;
    (void)earlyReturnAllowed;      /* fmi3DoStep never returns early: allowed or not, nothing changes */
    if (eventModeUsed) {
        instantiate_error(logMessage, instanceEnvironment, "fmi3InstantiateCoSimulation: eventModeUsed = true, "
                          "but this FMU has no event mode in Co-Simulation (hasEventMode = false)");
        return NULL;
    }
    if (nRequiredIntermediateVariables != 0) {
        instantiate_error(logMessage, instanceEnvironment, "fmi3InstantiateCoSimulation: "
                          "nRequiredIntermediateVariables = %u, but this FMU provides no intermediate update "
                          "(providesIntermediateUpdate = false)", (unsigned)nRequiredIntermediateVariables);
        return NULL;
    }
    return instantiate("fmi3InstantiateCoSimulation", TYPE_CS, instanceName, instantiationToken, loggingOn,
                       instanceEnvironment, logMessage);
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    instantiate_error(logMessage, instanceEnvironment, "fmi3InstantiateScheduledExecution: this FMU supports "
                      "Model Exchange and Co-Simulation only (no ScheduledExecution element)");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) {
    Instance *s = instance_of(instance);
    if (!s) return;
    log_call(s, "fmi3FreeInstance");
    s->magic = FREED_MAGIC;
    free(s->name);
    free(s);
}

/* -- initialization, termination, reset -------------------------------------------------- */

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    char a[40], b[40];
    GET_INSTANCE("fmi3EnterInitializationMode", MODE_INSTANTIATED)
    if (toleranceDefined && !(is_finite(tolerance) && tolerance > 0))
        return fail(s, "fmi3EnterInitializationMode: tolerance = %s must be a finite number > 0",
                    number(tolerance, a, sizeof a));
    if (!is_finite(startTime))
        return fail(s, "fmi3EnterInitializationMode: startTime = %s must be a finite number",
                    number(startTime, a, sizeof a));
    if (stopTimeDefined && !(is_finite(stopTime) && stopTime >= startTime))
        return fail(s, "fmi3EnterInitializationMode: stopTime = %s must be a finite number >= startTime = %s",
                    number(stopTime, a, sizeof a), number(startTime, b, sizeof b));
    s->d.time = startTime;
    s->d.mode = MODE_INITIALIZATION;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    GET_INSTANCE("fmi3ExitInitializationMode", MODE_INITIALIZATION)
    s->d.mode = s->type == TYPE_ME ? MODE_EVENT : MODE_STEP;
    return fmi3OK;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    GET_TYPED_INSTANCE("fmi3EnterEventMode", TYPE_ME, MODE_CONTINUOUS)
    s->d.mode = MODE_EVENT;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    GET_INSTANCE("fmi3Terminate", MODE_EVENT | MODE_CONTINUOUS | MODE_STEP)
    s->d.mode = MODE_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    GET_INSTANCE("fmi3Reset", MODE_ANY)
    set_start_values(s);
    s->d.mode = MODE_INSTANTIATED;
    return fmi3OK;
}

/* -- Float64 ------------------------------------------------------------------------------ */

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues) {
    size_t k;
    int index, kind;
    char a[40];
    GET_INSTANCE("fmi3GetFloat64", MODE_READABLE)
    SCALARS("fmi3GetFloat64")
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3GetFloat64", "valueReferences[]")
    NOT_NULL(values, "fmi3GetFloat64", "values[]")
    for (k = 0; k < nValueReferences; k++) {
        kind = float_kind(valueReferences[k], &index);
        switch (kind) {
        case VAR_ZETA: values[k] = s->d.zeta; break;
        case VAR_TIME: values[k] = s->d.time; break;
        case VAR_INPUT: values[k] = s->d.u[index]; break;
        case VAR_OUTPUT: values[k] = output(s, index); break;
        case VAR_CONSTANT: values[k] = flexsat_real_constants[index]; break;
        case VAR_STATE: values[k] = s->d.x[index]; break;
        case VAR_DERIVATIVE: values[k] = derivative(s, index); break;
        default:
            return fail(s, "fmi3GetFloat64: valueReferences[%u] = %u is not the value reference of a Float64 "
                           "variable", (unsigned)k, (unsigned)valueReferences[k]);
        }
        if (!is_finite(values[k]))     /* only a computed value can be */
            return refuse(s, "fmi3GetFloat64: %s = %s is not finite (overflow: the states or inputs are too "
                             "large); the instance is unchanged", float_name(kind, index),
                          number(values[k], a, sizeof a));
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues) {
    size_t k;
    int index, kind;
    char a[40];
    GET_INSTANCE("fmi3SetFloat64", MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS
                 | MODE_STEP)
    SCALARS("fmi3SetFloat64")
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3SetFloat64", "valueReferences[]")
    NOT_NULL(values, "fmi3SetFloat64", "values[]")
    /* every value checked first: a refused call changes nothing */
    for (k = 0; k < nValueReferences; k++) {
        kind = float_kind(valueReferences[k], &index);
        switch (kind) {
        case VAR_INPUT:
            if (!is_finite(values[k]))
                return fail(s, "fmi3SetFloat64: %s = %s must be a finite number (value not taken)",
                            float_name(kind, index), number(values[k], a, sizeof a));
            break;
        case VAR_ZETA:
            if (!(s->d.mode & (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_EVENT | MODE_STEP)))
                return fail(s, "fmi3SetFloat64: zeta is a tunable parameter: it can be set before and during "
                               "initialization, in event mode or in step mode, not in %s", mode_name(s->d.mode));
            if (!zeta_in_range(values[k]))
                return fail(s, "fmi3SetFloat64: zeta = %s out of range [0, 1) (value not taken)",
                            number(values[k], a, sizeof a));
            break;
        case VAR_STATE:
            if (!(s->d.mode & (MODE_INSTANTIATED | MODE_INITIALIZATION)))
                return fail(s, "fmi3SetFloat64: %s is a continuous state: its start value can be set only "
                               "before or during initialization (use fmi3SetContinuousStates), not in %s",
                            float_name(kind, index), mode_name(s->d.mode));
            if (!is_finite(values[k]))
                return fail(s, "fmi3SetFloat64: %s = %s must be a finite number (value not taken)",
                            float_name(kind, index), number(values[k], a, sizeof a));
            if (index / 2 >= kept_blocks(&s->d) && values[k] != 0.0)
                return fail(s, "fmi3SetFloat64: %s = %s: flexible mode %d is dropped by n_modes = %d (accepted "
                               "range 0 .. %d), its states are held at 0 (value not taken)",
                            float_name(kind, index), number(values[k], a, sizeof a),
                            index / 2 - FLEXSAT_N_RIGID + 1, s->d.n_modes, FLEXSAT_N_FLEXIBLE);
            break;
        case VAR_OUTPUT:
        case VAR_DERIVATIVE:
            return fail(s, "fmi3SetFloat64: %s is computed by the FMU and cannot be set", float_name(kind, index));
        case VAR_TIME:
            return fail(s, "fmi3SetFloat64: time is the independent variable: set by fmi3EnterInitializationMode, "
                           "fmi3SetTime (Model Exchange) or fmi3DoStep (Co-Simulation)");
        case VAR_CONSTANT:
            return fail(s, "fmi3SetFloat64: %s is a constant built into the generated code of this FMU; "
                           "rebuild the FMU to change it", float_name(kind, index));
        default:
            if (valueReferences[k] == FLEXSAT_VR_N_MODES)
                return fail(s, "fmi3SetFloat64: n_modes = %s: n_modes is an Int32 parameter, set by fmi3SetInt32 "
                               "to an integer in 0 .. %d (value not taken)", number(values[k], a, sizeof a),
                            FLEXSAT_N_FLEXIBLE);
            return fail(s, "fmi3SetFloat64: valueReferences[%u] = %u is not the value reference of a Float64 "
                           "variable", (unsigned)k, (unsigned)valueReferences[k]);
        }
    }
    for (k = 0; k < nValueReferences; k++) {
        kind = float_kind(valueReferences[k], &index);
        if (kind == VAR_INPUT) s->d.u[index] = values[k];
        else if (kind == VAR_ZETA) s->d.zeta = values[k];
        else s->d.x[index] = index / 2 >= kept_blocks(&s->d) ? 0.0 : values[k];
    }
    return fmi3OK;
}

/* -- Int32: n_modes -------------------------------------------------------------------------- */

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Int32 values[], size_t nValues) {
    size_t k;
    GET_INSTANCE("fmi3GetInt32", MODE_READABLE)
    SCALARS("fmi3GetInt32")
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3GetInt32", "valueReferences[]")
    NOT_NULL(values, "fmi3GetInt32", "values[]")
    for (k = 0; k < nValueReferences; k++) {
        if (valueReferences[k] != FLEXSAT_VR_N_MODES)
            return fail(s, "fmi3GetInt32: valueReferences[%u] = %u is not the value reference of an Int32 "
                           "variable (n_modes is %u)", (unsigned)k, (unsigned)valueReferences[k],
                        (unsigned)FLEXSAT_VR_N_MODES);
        values[k] = s->d.n_modes;
    }
    return fmi3OK;
}

/* n_modes: a fixed parameter, set before or during initialization; every value checked first */
fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Int32 values[], size_t nValues) {
    size_t k;
    int m;
    char a[40];
    GET_INSTANCE("fmi3SetInt32", MODE_ANY & ~MODE_ERROR)
    SCALARS("fmi3SetInt32")
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3SetInt32", "valueReferences[]")
    NOT_NULL(values, "fmi3SetInt32", "values[]")
    for (k = 0; k < nValueReferences; k++) {
        if (valueReferences[k] != FLEXSAT_VR_N_MODES)
            return fail(s, "fmi3SetInt32: valueReferences[%u] = %u is not the value reference of an Int32 "
                           "variable (n_modes is %u)", (unsigned)k, (unsigned)valueReferences[k],
                        (unsigned)FLEXSAT_VR_N_MODES);
        if (!(s->d.mode & (MODE_INSTANTIATED | MODE_INITIALIZATION)))
            return fail(s, "fmi3SetInt32: n_modes = %d: n_modes is a fixed parameter (accepted range 0 .. %d): "
                           "it can be set only before or during initialization, not in %s (value not taken)",
                        (int)values[k], FLEXSAT_N_FLEXIBLE, mode_name(s->d.mode));
        if (values[k] < 0 || values[k] > FLEXSAT_N_FLEXIBLE)
            return fail(s, "fmi3SetInt32: n_modes = %d out of range 0 .. %d (flexible modes kept, of the %d "
                           "this FMU is compiled with; value not taken)", (int)values[k], FLEXSAT_N_FLEXIBLE,
                        FLEXSAT_N_FLEXIBLE);
    }
    m = (int)values[nValueReferences - 1];     /* the last one given holds */
    for (k = 2 * (size_t)(FLEXSAT_N_RIGID + m); k < NX; k++)
        if (s->d.x[k] != 0.0)
            return fail(s, "fmi3SetInt32: n_modes = %d (accepted range 0 .. %d) would drop flexible mode %d, "
                           "whose state %s = %s is not 0 (the states of a dropped mode are held at 0; value "
                           "not taken)", m, FLEXSAT_N_FLEXIBLE, (int)(k / 2) - FLEXSAT_N_RIGID + 1,
                        flexsat_state_names[k], number(s->d.x[k], a, sizeof a));
    s->d.n_modes = m;
    s->cache_valid = 0;
    return fmi3OK;
}

/* -- types this FMU has no variables of: an empty request is fine, any other an error ---------- */

#define NO_VARIABLES_GET(function, type_name_, ctype)                                                          \
    fmi3Status function(fmi3Instance instance, const fmi3ValueReference valueReferences[],                    \
                        size_t nValueReferences, ctype values[], size_t nValues) {                            \
        GET_INSTANCE(#function, MODE_READABLE)                                                                 \
        (void)values; (void)nValues;                                                                           \
        if (nValueReferences == 0) return fmi3OK;                                                              \
        NOT_NULL(valueReferences, #function, "valueReferences[]")                                              \
        return fail(s, "%s: valueReferences[0] = %u: this FMU has no %s variables", #function,                 \
                    (unsigned)valueReferences[0], type_name_);                                                 \
    }
#define NO_VARIABLES_SET(function, type_name_, ctype)                                                          \
    fmi3Status function(fmi3Instance instance, const fmi3ValueReference valueReferences[],                    \
                        size_t nValueReferences, const ctype values[], size_t nValues) {                      \
        GET_INSTANCE(#function, MODE_ANY & ~MODE_ERROR)                                                        \
        (void)values; (void)nValues;                                                                           \
        if (nValueReferences == 0) return fmi3OK;                                                              \
        NOT_NULL(valueReferences, #function, "valueReferences[]")                                              \
        return fail(s, "%s: valueReferences[0] = %u: this FMU has no %s variables", #function,                 \
                    (unsigned)valueReferences[0], type_name_);                                                 \
    }

NO_VARIABLES_GET(fmi3GetFloat32, "Float32", fmi3Float32)
NO_VARIABLES_GET(fmi3GetInt8, "Int8", fmi3Int8)
NO_VARIABLES_GET(fmi3GetUInt8, "UInt8", fmi3UInt8)
NO_VARIABLES_GET(fmi3GetInt16, "Int16", fmi3Int16)
NO_VARIABLES_GET(fmi3GetUInt16, "UInt16", fmi3UInt16)
NO_VARIABLES_GET(fmi3GetUInt32, "UInt32", fmi3UInt32)
NO_VARIABLES_GET(fmi3GetInt64, "Int64", fmi3Int64)
NO_VARIABLES_GET(fmi3GetUInt64, "UInt64", fmi3UInt64)
NO_VARIABLES_GET(fmi3GetBoolean, "Boolean", fmi3Boolean)
NO_VARIABLES_GET(fmi3GetString, "String", fmi3String)
NO_VARIABLES_SET(fmi3SetFloat32, "Float32", fmi3Float32)
NO_VARIABLES_SET(fmi3SetInt8, "Int8", fmi3Int8)
NO_VARIABLES_SET(fmi3SetUInt8, "UInt8", fmi3UInt8)
NO_VARIABLES_SET(fmi3SetInt16, "Int16", fmi3Int16)
NO_VARIABLES_SET(fmi3SetUInt16, "UInt16", fmi3UInt16)
NO_VARIABLES_SET(fmi3SetUInt32, "UInt32", fmi3UInt32)
NO_VARIABLES_SET(fmi3SetInt64, "Int64", fmi3Int64)
NO_VARIABLES_SET(fmi3SetUInt64, "UInt64", fmi3UInt64)
NO_VARIABLES_SET(fmi3SetBoolean, "Boolean", fmi3Boolean)
NO_VARIABLES_SET(fmi3SetString, "String", fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues) {
    GET_INSTANCE("fmi3GetBinary", MODE_READABLE)
    (void)valueSizes; (void)values; (void)nValues;
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3GetBinary", "valueReferences[]")
    return fail(s, "fmi3GetBinary: valueReferences[0] = %u: this FMU has no Binary variables",
                (unsigned)valueReferences[0]);
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
    GET_INSTANCE("fmi3SetBinary", MODE_ANY & ~MODE_ERROR)
    (void)valueSizes; (void)values; (void)nValues;
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3SetBinary", "valueReferences[]")
    return fail(s, "fmi3SetBinary: valueReferences[0] = %u: this FMU has no Binary variables",
                (unsigned)valueReferences[0]);
}

/* clocks, intervals and shifts: this FMU has no clocks */
#define UNUSED1(a) (void)(a)
#define UNUSED2(a, b) (void)(a); (void)(b)
#define UNUSED3(a, b, c) (void)(a); (void)(b); (void)(c)

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Clock values[]) {
    GET_INSTANCE("fmi3GetClock", MODE_ANY)
    UNUSED1(values);
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3GetClock", "valueReferences[]")
    return fail(s, "fmi3GetClock: valueReferences[0] = %u: this FMU has no clocks", (unsigned)valueReferences[0]);
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Clock values[]) {
    GET_INSTANCE("fmi3SetClock", MODE_ANY)
    UNUSED1(values);
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3SetClock", "valueReferences[]")
    return fail(s, "fmi3SetClock: valueReferences[0] = %u: this FMU has no clocks", (unsigned)valueReferences[0]);
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[]) {
    GET_INSTANCE("fmi3GetIntervalDecimal", MODE_ANY)
    UNUSED2(intervals, qualifiers);
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3GetIntervalDecimal", "valueReferences[]")
    return fail(s, "fmi3GetIntervalDecimal: valueReferences[0] = %u: this FMU has no clocks",
                (unsigned)valueReferences[0]);
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    GET_INSTANCE("fmi3GetIntervalFraction", MODE_ANY)
    UNUSED3(counters, resolutions, qualifiers);
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3GetIntervalFraction", "valueReferences[]")
    return fail(s, "fmi3GetIntervalFraction: valueReferences[0] = %u: this FMU has no clocks",
                (unsigned)valueReferences[0]);
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[]) {
    GET_INSTANCE("fmi3GetShiftDecimal", MODE_ANY)
    UNUSED1(shifts);
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3GetShiftDecimal", "valueReferences[]")
    return fail(s, "fmi3GetShiftDecimal: valueReferences[0] = %u: this FMU has no clocks",
                (unsigned)valueReferences[0]);
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    GET_INSTANCE("fmi3GetShiftFraction", MODE_ANY)
    UNUSED2(counters, resolutions);
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3GetShiftFraction", "valueReferences[]")
    return fail(s, "fmi3GetShiftFraction: valueReferences[0] = %u: this FMU has no clocks",
                (unsigned)valueReferences[0]);
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[]) {
    GET_INSTANCE("fmi3SetIntervalDecimal", MODE_ANY)
    UNUSED1(intervals);
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3SetIntervalDecimal", "valueReferences[]")
    return fail(s, "fmi3SetIntervalDecimal: valueReferences[0] = %u: this FMU has no clocks",
                (unsigned)valueReferences[0]);
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
    GET_INSTANCE("fmi3SetIntervalFraction", MODE_ANY)
    UNUSED2(counters, resolutions);
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3SetIntervalFraction", "valueReferences[]")
    return fail(s, "fmi3SetIntervalFraction: valueReferences[0] = %u: this FMU has no clocks",
                (unsigned)valueReferences[0]);
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[]) {
    GET_INSTANCE("fmi3SetShiftDecimal", MODE_ANY)
    UNUSED1(shifts);
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3SetShiftDecimal", "valueReferences[]")
    return fail(s, "fmi3SetShiftDecimal: valueReferences[0] = %u: this FMU has no clocks",
                (unsigned)valueReferences[0]);
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[]) {
    GET_INSTANCE("fmi3SetShiftFraction", MODE_ANY)
    UNUSED2(counters, resolutions);
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3SetShiftFraction", "valueReferences[]")
    return fail(s, "fmi3SetShiftFraction: valueReferences[0] = %u: this FMU has no clocks",
                (unsigned)valueReferences[0]);
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    GET_INSTANCE("fmi3ActivateModelPartition", MODE_ANY)
    (void)activationTime;
    return fail(s, "fmi3ActivateModelPartition: clockReference = %u: this FMU has no clocks and no Scheduled "
                   "Execution interface", (unsigned)clockReference);
}

/* -- variable dependencies, derivatives, configuration: not provided -------------------------- */

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    GET_INSTANCE("fmi3GetNumberOfVariableDependencies", MODE_ANY)
    (void)nDependencies;
    return fail(s, "fmi3GetNumberOfVariableDependencies: valueReference = %u: not provided "
                   "(providesPerElementDependencies = false; the dependencies are in modelDescription.xml)",
                (unsigned)valueReference);
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    GET_INSTANCE("fmi3GetVariableDependencies", MODE_ANY)
    (void)elementIndicesOfDependent; (void)independents; (void)elementIndicesOfIndependents;
    (void)dependencyKinds; (void)nDependencies;
    return fail(s, "fmi3GetVariableDependencies: dependent = %u: not provided (providesPerElementDependencies "
                   "= false; the dependencies are in modelDescription.xml)", (unsigned)dependent);
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    GET_INSTANCE("fmi3GetDirectionalDerivative", MODE_ANY)
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
    (void)nSensitivity;
    return fail(s, "fmi3GetDirectionalDerivative: not provided by this FMU (providesDirectionalDerivatives = "
                   "false)");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    GET_INSTANCE("fmi3GetAdjointDerivative", MODE_ANY)
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
    (void)nSensitivity;
    return fail(s, "fmi3GetAdjointDerivative: not provided by this FMU (providesAdjointDerivatives = false)");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    GET_INSTANCE("fmi3EnterConfigurationMode", MODE_ANY)
    return fail(s, "fmi3EnterConfigurationMode: this FMU has no structural parameters (no configuration mode)");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    GET_INSTANCE("fmi3ExitConfigurationMode", MODE_ANY)
    return fail(s, "fmi3ExitConfigurationMode: this FMU has no structural parameters (no configuration mode)");
}

/* -- FMU state ------------------------------------------------------------------------------ */

static int mode_valid_for(int type, int mode) {
    int common = MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_TERMINATED | MODE_ERROR;
    int own = type == TYPE_ME ? (MODE_EVENT | MODE_CONTINUOUS) : MODE_STEP;
    return (mode & (common | own)) != 0 && (mode & (mode - 1)) == 0;
}

static const char *check_dynamic(const Dynamic *d, int type) {
    int k;
    if (!mode_valid_for(type, d->mode)) return "its mode is not one of this interface type";
    if (!is_finite(d->time)) return "its time is not finite";
    if (!zeta_in_range(d->zeta)) return "its zeta is out of range [0, 1)";
    if (d->n_modes < 0 || d->n_modes > FLEXSAT_N_FLEXIBLE)
        return "its n_modes is out of range 0 .. " TEXT(FLEXSAT_N_FLEXIBLE);
    for (k = 0; k < NU; k++) if (!is_finite(d->u[k])) return "an input is not finite";
    for (k = 0; k < NX; k++) if (!is_finite(d->x[k])) return "a state is not finite";
    for (k = 2 * kept_blocks(d); k < NX; k++)
        if (d->x[k] != 0.0) return "a state of a mode dropped by its n_modes is not 0";
    return NULL;
}

static SavedState *saved_of(fmi3FMUState state) {
    SavedState *p = (SavedState *)state;
    if (!p || p->magic != STATE_MAGIC) return NULL;
    return p;
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    SavedState *p;
    GET_INSTANCE("fmi3GetFMUState", MODE_ANY)
    NOT_NULL(FMUState, "fmi3GetFMUState", "FMUState")
    if (*FMUState) {
        p = saved_of(*FMUState);
        if (!p) return fail(s, "fmi3GetFMUState: *FMUState is neither NULL nor an FMU state of this FMU");
    } else {
        p = (SavedState *)calloc(1, sizeof(SavedState));
        if (!p) return fail(s, "fmi3GetFMUState: out of memory");
        p->magic = STATE_MAGIC;
    }
    p->type = s->type;
    p->d = s->d;
    *FMUState = p;
    return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    SavedState *p;
    const char *problem;
    GET_INSTANCE("fmi3SetFMUState", MODE_ANY)
    p = saved_of(FMUState);
    if (!p) return fail(s, "fmi3SetFMUState: FMUState is not an FMU state of this FMU (NULL or freed?)");
    if (p->type != s->type)
        return fail(s, "fmi3SetFMUState: the FMU state was taken from a %s instance; this instance is %s",
                    type_name(p->type), type_name(s->type));
    problem = check_dynamic(&p->d, s->type);
    if (problem) return fail(s, "fmi3SetFMUState: invalid FMU state: %s", problem);
    s->d = p->d;
    s->cache_valid = 0;
    return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    SavedState *p;
    GET_INSTANCE("fmi3FreeFMUState", MODE_ANY)
    NOT_NULL(FMUState, "fmi3FreeFMUState", "FMUState")
    if (!*FMUState) return fmi3OK;
    p = saved_of(*FMUState);
    if (!p) return fail(s, "fmi3FreeFMUState: *FMUState is not an FMU state of this FMU");
    p->magic = FREED_MAGIC;
    free(p);
    *FMUState = NULL;
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size) {
    GET_INSTANCE("fmi3SerializedFMUStateSize", MODE_ANY)
    NOT_NULL(size, "fmi3SerializedFMUStateSize", "size")
    if (!saved_of(FMUState)) return fail(s, "fmi3SerializedFMUStateSize: FMUState is not an FMU state of this FMU");
    *size = SERIAL_SIZE;
    return fmi3OK;
}

/* integers and doubles in native byte order; the byte-order mark detects a foreign one */
static void put_u32(unsigned char *buffer, size_t *at, uint32_t value) {
    memcpy(buffer + *at, &value, 4);
    *at += 4;
}

static uint32_t get_u32(const unsigned char *buffer, size_t *at) {
    uint32_t value;
    memcpy(&value, buffer + *at, 4);
    *at += 4;
    return value;
}

static void put_double(unsigned char *buffer, size_t *at, double value) {
    memcpy(buffer + *at, &value, 8);
    *at += 8;
}

static double get_double(const unsigned char *buffer, size_t *at) {
    double value;
    memcpy(&value, buffer + *at, 8);
    *at += 8;
    return value;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size) {
    SavedState *p;
    unsigned char *out = (unsigned char *)serializedState;
    size_t at = 8;
    int k;
    char guid[SERIAL_GUID_SIZE];
    GET_INSTANCE("fmi3SerializeFMUState", MODE_ANY)
    p = saved_of(FMUState);
    if (!p) return fail(s, "fmi3SerializeFMUState: FMUState is not an FMU state of this FMU");
    NOT_NULL(serializedState, "fmi3SerializeFMUState", "serializedState")
    if (size != SERIAL_SIZE)
        return fail(s, "fmi3SerializeFMUState: size = %u, but a serialized state has %u bytes "
                       "(fmi3SerializedFMUStateSize)", (unsigned)size, (unsigned)SERIAL_SIZE);
    memset(out, 0, size);
    memcpy(out, SERIAL_MAGIC, 8);
    put_u32(out, &at, SERIAL_VERSION);
    put_u32(out, &at, SERIAL_BYTE_ORDER);
    put_u32(out, &at, (unsigned)SERIAL_SIZE);
    put_u32(out, &at, (unsigned)NX);
    put_u32(out, &at, (unsigned)p->type);
    put_u32(out, &at, (unsigned)p->d.mode);
    put_u32(out, &at, (unsigned)p->d.n_modes);
    memset(guid, 0, sizeof guid);
    strncpy(guid, FLEXSAT_GUID, sizeof guid - 1);
    memcpy(out + at, guid, SERIAL_GUID_SIZE);
    at += SERIAL_GUID_SIZE;
    put_double(out, &at, p->d.time);
    put_double(out, &at, p->d.zeta);
    for (k = 0; k < NU; k++) put_double(out, &at, p->d.u[k]);
    for (k = 0; k < NX; k++) put_double(out, &at, p->d.x[k]);
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    const unsigned char *in = (const unsigned char *)serializedState;
    size_t at = 8;
    uint32_t version, order, total, states, type, modes;
    char guid[SERIAL_GUID_SIZE];
    SavedState decoded, *p;
    const char *problem;
    int k;
    GET_INSTANCE("fmi3DeserializeFMUState", MODE_ANY)
    NOT_NULL(serializedState, "fmi3DeserializeFMUState", "serializedState")
    NOT_NULL(FMUState, "fmi3DeserializeFMUState", "FMUState")
    if (size < SERIAL_HEADER_SIZE || memcmp(in, SERIAL_MAGIC, 8) != 0)
        return fail(s, "fmi3DeserializeFMUState: not a serialized state of a flexsat native FMI 3.0 FMU "
                       "(%u bytes, no header)", (unsigned)size);
    version = get_u32(in, &at);
    order = get_u32(in, &at);
    total = get_u32(in, &at);
    states = get_u32(in, &at);
    type = get_u32(in, &at);
    memset(&decoded, 0, sizeof decoded);
    decoded.d.mode = (int)get_u32(in, &at);      /* checked by check_dynamic */
    modes = get_u32(in, &at);
    decoded.d.n_modes = modes <= (uint32_t)FLEXSAT_N_FLEXIBLE ? (int)modes : -1;
    memcpy(guid, in + at, SERIAL_GUID_SIZE);
    guid[SERIAL_GUID_SIZE - 1] = '\0';
    at += SERIAL_GUID_SIZE;
    if (version != SERIAL_VERSION)
        return fail(s, "fmi3DeserializeFMUState: serialization version %u, this FMU reads version %u",
                    (unsigned)version, SERIAL_VERSION);
    if (order != SERIAL_BYTE_ORDER)
        return fail(s, "fmi3DeserializeFMUState: the state was serialized with another byte order");
    if (strcmp(guid, FLEXSAT_GUID) != 0)
        return fail(s, "fmi3DeserializeFMUState: the state belongs to another FMU (instantiation token \"%s\", "
                       "this FMU \"%s\")", guid, FLEXSAT_GUID);
    if (total != SERIAL_SIZE || size != SERIAL_SIZE || states != (unsigned)NX)
        return fail(s, "fmi3DeserializeFMUState: size = %u bytes (header: %u bytes, %u states); this FMU "
                       "expects %u bytes, %u states", (unsigned)size, (unsigned)total, (unsigned)states,
                    (unsigned)SERIAL_SIZE, (unsigned)NX);
    if (type != TYPE_ME && type != TYPE_CS)
        return fail(s, "fmi3DeserializeFMUState: invalid interface type %u", (unsigned)type);
    decoded.magic = STATE_MAGIC;
    decoded.type = (int)type;
    decoded.d.time = get_double(in, &at);
    decoded.d.zeta = get_double(in, &at);
    for (k = 0; k < NU; k++) decoded.d.u[k] = get_double(in, &at);
    for (k = 0; k < NX; k++) decoded.d.x[k] = get_double(in, &at);
    problem = check_dynamic(&decoded.d, decoded.type);
    if (problem) return fail(s, "fmi3DeserializeFMUState: invalid FMU state: %s", problem);
    if (*FMUState) {
        p = saved_of(*FMUState);
        if (!p) return fail(s, "fmi3DeserializeFMUState: *FMUState is neither NULL nor an FMU state of this FMU");
    } else {
        p = (SavedState *)calloc(1, sizeof(SavedState));
        if (!p) return fail(s, "fmi3DeserializeFMUState: out of memory");
    }
    *p = decoded;
    *FMUState = p;
    return fmi3OK;
}

/* -- Model Exchange (and the event mode functions) --------------------------------------------- */

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    GET_INSTANCE("fmi3EvaluateDiscreteStates", MODE_ANY)
    return fail(s, "fmi3EvaluateDiscreteStates: not provided (providesEvaluateDiscreteStates = false: this FMU "
                   "has no discrete states)");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    GET_TYPED_INSTANCE("fmi3UpdateDiscreteStates", TYPE_ME, MODE_EVENT)
    NOT_NULL(discreteStatesNeedUpdate, "fmi3UpdateDiscreteStates", "discreteStatesNeedUpdate")
    NOT_NULL(terminateSimulation, "fmi3UpdateDiscreteStates", "terminateSimulation")
    NOT_NULL(nominalsOfContinuousStatesChanged, "fmi3UpdateDiscreteStates", "nominalsOfContinuousStatesChanged")
    NOT_NULL(valuesOfContinuousStatesChanged, "fmi3UpdateDiscreteStates", "valuesOfContinuousStatesChanged")
    NOT_NULL(nextEventTimeDefined, "fmi3UpdateDiscreteStates", "nextEventTimeDefined")
    NOT_NULL(nextEventTime, "fmi3UpdateDiscreteStates", "nextEventTime")
    *discreteStatesNeedUpdate = fmi3False;
    *terminateSimulation = fmi3False;
    *nominalsOfContinuousStatesChanged = fmi3False;
    *valuesOfContinuousStatesChanged = fmi3False;
    *nextEventTimeDefined = fmi3False;
    *nextEventTime = 0.0;
    return fmi3OK;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    GET_TYPED_INSTANCE("fmi3EnterContinuousTimeMode", TYPE_ME, MODE_EVENT)
    s->d.mode = MODE_CONTINUOUS;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    GET_TYPED_INSTANCE("fmi3CompletedIntegratorStep", TYPE_ME, MODE_CONTINUOUS)
    (void)noSetFMUStatePriorToCurrentPoint;
    NOT_NULL(enterEventMode, "fmi3CompletedIntegratorStep", "enterEventMode")
    NOT_NULL(terminateSimulation, "fmi3CompletedIntegratorStep", "terminateSimulation")
    *enterEventMode = fmi3False;
    *terminateSimulation = fmi3False;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    char a[40];
    GET_TYPED_INSTANCE("fmi3SetTime", TYPE_ME, MODE_EVENT | MODE_CONTINUOUS)
    if (!is_finite(time)) return fail(s, "fmi3SetTime: time = %s must be a finite number", number(time, a, sizeof a));
    s->d.time = time;
    return fmi3OK;
}

#define STATE_COUNT(function)                                                                  \
    if (nContinuousStates != NX)                                                               \
        return fail(s, "%s: nContinuousStates = %u, this FMU has %u continuous states", function, \
                    (unsigned)nContinuousStates, (unsigned)NX);

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    size_t k;
    char a[40];
    GET_TYPED_INSTANCE("fmi3SetContinuousStates", TYPE_ME, MODE_CONTINUOUS)
    STATE_COUNT("fmi3SetContinuousStates")
    NOT_NULL(continuousStates, "fmi3SetContinuousStates", "continuousStates[]")
    for (k = 0; k < nContinuousStates; k++)
        if (!is_finite(continuousStates[k]))
            return fail(s, "fmi3SetContinuousStates: continuousStates[%u] (%s) = %s must be a finite number "
                           "(states not taken)", (unsigned)k, flexsat_state_names[k],
                        number(continuousStates[k], a, sizeof a));
    for (k = 0; k < nContinuousStates; k++)      /* a block dropped by n_modes: held at 0 */
        s->d.x[k] = k < 2 * (size_t)kept_blocks(&s->d) ? continuousStates[k] : 0.0;
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
    size_t k;
    char a[40];
    GET_TYPED_INSTANCE("fmi3GetContinuousStateDerivatives", TYPE_ME, MODE_ME_READABLE)
    STATE_COUNT("fmi3GetContinuousStateDerivatives")
    NOT_NULL(derivatives, "fmi3GetContinuousStateDerivatives", "derivatives[]")
    for (k = 0; k < nContinuousStates; k++) {
        derivatives[k] = derivative(s, (int)k);
        if (!is_finite(derivatives[k]))
            return refuse(s, "fmi3GetContinuousStateDerivatives: %s = %s is not finite (overflow: the states or "
                             "inputs are too large); the instance is unchanged", flexsat_derivative_names[k],
                          number(derivatives[k], a, sizeof a));
    }
    return fmi3OK;
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators) {
    GET_TYPED_INSTANCE("fmi3GetEventIndicators", TYPE_ME, MODE_ME_READABLE)
    (void)eventIndicators;
    if (nEventIndicators != 0)
        return fail(s, "fmi3GetEventIndicators: nEventIndicators = %u, this FMU has no event indicators",
                    (unsigned)nEventIndicators);
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates) {
    size_t k;
    GET_TYPED_INSTANCE("fmi3GetContinuousStates", TYPE_ME, MODE_ME_READABLE)
    STATE_COUNT("fmi3GetContinuousStates")
    NOT_NULL(continuousStates, "fmi3GetContinuousStates", "continuousStates[]")
    for (k = 0; k < nContinuousStates; k++) continuousStates[k] = s->d.x[k];
    return fmi3OK;
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates) {
    size_t k;
    GET_TYPED_INSTANCE("fmi3GetNominalsOfContinuousStates", TYPE_ME, MODE_INSTANTIATED | MODE_ME_READABLE)
    STATE_COUNT("fmi3GetNominalsOfContinuousStates")
    NOT_NULL(nominals, "fmi3GetNominalsOfContinuousStates", "nominals[]")
    for (k = 0; k < nContinuousStates; k++) nominals[k] = flexsat_nominal[k];
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    GET_TYPED_INSTANCE("fmi3GetNumberOfEventIndicators", TYPE_ME, MODE_ANY)
    NOT_NULL(nEventIndicators, "fmi3GetNumberOfEventIndicators", "nEventIndicators")
    *nEventIndicators = 0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    GET_TYPED_INSTANCE("fmi3GetNumberOfContinuousStates", TYPE_ME, MODE_ANY)
    NOT_NULL(nContinuousStates, "fmi3GetNumberOfContinuousStates", "nContinuousStates")
    *nContinuousStates = NX;
    return fmi3OK;
}

/* -- Co-Simulation ---------------------------------------------------------------------------- */

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    /* step mode follows event mode, which a Co-Simulation instance of this FMU never enters (hasEventMode =
     * false): the sequence check refuses every call */
    GET_TYPED_INSTANCE("fmi3EnterStepMode", TYPE_CS, MODE_EVENT)
    s->d.mode = MODE_STEP;
    return fmi3OK;
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
    GET_TYPED_INSTANCE("fmi3GetOutputDerivatives", TYPE_CS, MODE_ANY)
    (void)valueReferences; (void)orders; (void)values; (void)nValues;
    if (nValueReferences == 0) return fmi3OK;
    return fail(s, "fmi3GetOutputDerivatives: not supported (maxOutputDerivativeOrder = 0)");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    char a[40], b[40], w[40];
    double h = communicationStepSize, end;
    int j, k;
    GET_TYPED_INSTANCE("fmi3DoStep", TYPE_CS, MODE_STEP)
    (void)noSetFMUStatePriorToCurrentPoint;
    NOT_NULL(eventHandlingNeeded, "fmi3DoStep", "eventHandlingNeeded")
    NOT_NULL(terminateSimulation, "fmi3DoStep", "terminateSimulation")
    NOT_NULL(earlyReturn, "fmi3DoStep", "earlyReturn")
    NOT_NULL(lastSuccessfulTime, "fmi3DoStep", "lastSuccessfulTime")
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = s->d.time;
    if (!(is_finite(h) && h > 0))
        return fail(s, "fmi3DoStep: communicationStepSize = %s must be a finite number > 0", number(h, a, sizeof a));
    if (!is_finite(currentCommunicationPoint))
        return fail(s, "fmi3DoStep: currentCommunicationPoint = %s must be a finite number",
                    number(currentCommunicationPoint, a, sizeof a));
    end = currentCommunicationPoint + h;
    if (!is_finite(end))
        return refuse(s, "fmi3DoStep: currentCommunicationPoint + communicationStepSize = %s + %s is not finite "
                         "(overflow); step refused, the instance is unchanged",
                      number(currentCommunicationPoint, a, sizeof a), number(h, b, sizeof b));
    if (!s->cache_valid || s->cache_h != h || s->cache_zeta != s->d.zeta || s->cache_n_modes != s->d.n_modes) {
        j = compute_zoh(s, h);
        if (j >= 0)
            return refuse(s, "fmi3DoStep: communicationStepSize = %s is too large: the exact zero-order hold of "
                             "the mode of %s, %s (w = %s rad/s) is not finite (overflow); step refused, the "
                             "instance is unchanged (retry with a smaller step)", number(h, a, sizeof a),
                          flexsat_state_names[2 * j], flexsat_state_names[2 * j + 1],
                          number(flexsat_omega[j], w, sizeof w));
    }
    k = advance(s);
    if (k >= 0)
        return refuse(s, "fmi3DoStep: the step of communicationStepSize = %s from t = %s makes %s = %s (overflow); "
                         "step refused, the instance is unchanged (retry with a smaller step)",
                      number(h, a, sizeof a), number(currentCommunicationPoint, b, sizeof b),
                      flexsat_state_names[k], number(s->x_next[k], w, sizeof w));
    memcpy(s->d.x, s->x_next, sizeof s->d.x);
    s->d.time = end;
    *lastSuccessfulTime = end;
    return fmi3OK;
}
