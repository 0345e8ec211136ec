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
 * The model (the instance, outputs, derivatives, the zero-order hold, the truncation to n_modes, the
 * checks of a value or an FMU state, the serialization) is flexsat_native_plant_core.h, which the FMI
 * 2.0 build includes too: both builds run the same arithmetic, so they give the same doubles
 * (tests/test_native_fmi3.py compares them bit for bit).  This file is the FMI 3.0 API layer on it.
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
 * Build a binary FMU (flexsat_native_plant_core.h and modal_data.h beside this file):
 *     cc -std=c99 -O2 -shared -fPIC -fvisibility=hidden flexsat_native_plant_fmi3.c -lm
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

#define INSTANCE_MAGIC 0x464c5833u  /* "FLX3" */
#define STATE_MAGIC 0x464c5834u
#define SERIAL_MAGIC "FLXNAT3"      /* 8 bytes with its NUL: not readable as a 2.0 build's state */
#define SERIAL_VERSION 1u
/* the words of this FMI version in the core's messages */
#define FMI_PREFIX "fmi3"
#define REAL_NAME "Float64"
#define INTEGER_NAME "Int32"
#define VR_NAME "valueReferences"
#define STEP_WHEN "in step mode"
#define SERIAL_FMU_NAME "flexsat native FMI 3.0 FMU"
#define STATE_NAME "FMUState"
#define TOKEN_NAME "instantiation token"
#define STEP_MODE_NAME "step mode"
#define ERROR_STATE_NAME "error state (after an earlier fmi3Error: only fmi3Get*, FMU states, " \
                         "fmi3Reset and fmi3FreeInstance are allowed)"

/* what an instance keeps of the importer's callbacks (FMI 3.0 has no memory callbacks: calloc/free) */
typedef struct {
    fmi3LogMessageCallback logger;
    fmi3InstanceEnvironment environment;
} Callbacks;

/* the instance, the model and the FMU state: shared with the FMI 2.0 build */
#include "flexsat_native_plant_core.h"

#define VR_TIME (FLEXSAT_VR_DERIVATIVE0 + (unsigned)NX)

/* -- logging ------------------------------------------------------------------------ */

static void emit(Instance *s, fmi3Status status, const char *category, const char *format, va_list args) {
    char text[MESSAGE_SIZE];
    if (!s->callbacks.logger) return;
    vsnprintf(text, sizeof text, format, args);
    s->callbacks.logger(s->callbacks.environment, status, category, text);
}

static void log_call(Instance *s, const char *function) {
    if (s->logging_on && s->log_calls && s->callbacks.logger) s->callbacks.logger(s->callbacks.environment, fmi3OK, "logCalls", function);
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
/* The instance of a call, checked (the instance, its interface type, the calling sequence): a failure is
 * logged and returns fmi3Error (and enters the error state, but for a pointer that is not an instance). */
#define GET_INSTANCE(function, modes) GET_TYPED_INSTANCE(function, -1, modes)

#define GET_TYPED_INSTANCE(function, type, modes)                                        \
    char sequence_problem[MESSAGE_SIZE];                                                 \
    Instance *s = instance_of(instance);                                                 \
    if (!s) return fmi3Error;                                                            \
    log_call(s, function);                                                               \
    if (call_problem(s, function, type, modes, sequence_problem)) return fail(s, "%s", sequence_problem);

#define NOT_NULL(pointer, function, what)                                          \
    if (!(pointer)) return fail(s, "%s: %s must not be NULL", function, what);

/* every variable is a scalar: one value per value reference */
#define SCALARS(function)                                                                          \
    if (nValues != nValueReferences)                                                               \
        return fail(s, "%s: nValues = %u, expected nValueReferences = %u (every variable of this FMU " \
                       "is a scalar)", function, (unsigned)nValues, (unsigned)nValueReferences);

/* -- value references ---------------------------------------------------------------- */

/* the kind of a Float64 variable: those of the 2.0 build, and the independent variable time */
static int float_kind(fmi3ValueReference vr, int *index) {
    if (vr == VR_TIME) {
        *index = 0;
        return VAR_TIME;
    }
    return variable_kind(vr, index);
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
    s->callbacks.logger = logger;
    s->callbacks.environment = environment;
    init_instance(s, type, loggingOn);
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
    use_n_modes(s);
    s->d.mode = MODE_INSTANTIATED;
    return fmi3OK;
}

/* -- Float64 ------------------------------------------------------------------------------ */

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues) {
    size_t k;
    int index, kind;
    char a[40];
    int every_output = 0;    /* s->y holds every output of the present states */
    GET_INSTANCE("fmi3GetFloat64", MODE_READABLE)
    SCALARS("fmi3GetFloat64")
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3GetFloat64", "valueReferences[]")
    NOT_NULL(values, "fmi3GetFloat64", "values[]")
    /* the usual call, several outputs only: every output at once (all_outputs: the same values as
     * output()), then copied (a value that is not finite is reported by the general loop below) */
    if (4 * nValueReferences >= (size_t)NY) {
        for (k = 0; k < nValueReferences; k++)
            if (valueReferences[k] - FLEXSAT_VR_OUTPUT0 >= (fmi3ValueReference)NY) break;
        if (k == nValueReferences) {
            all_outputs(s);
            every_output = 1;
            for (k = 0; k < nValueReferences; k++) {
                values[k] = s->y[valueReferences[k] - FLEXSAT_VR_OUTPUT0];
                if (!is_finite(values[k])) break;
            }
            if (k == nValueReferences) return fmi3OK;
        }
    }
    for (k = 0; k < nValueReferences; k++) {
        kind = float_kind(valueReferences[k], &index);
        switch (kind) {
        case VAR_ZETA: values[k] = s->d.zeta; break;
        case VAR_TIME: values[k] = s->d.time; break;
        case VAR_INPUT: values[k] = s->d.u[index]; break;
        case VAR_OUTPUT: values[k] = every_output ? s->y[index] : output(s, index); break;
        case VAR_CONSTANT: values[k] = flexsat_real_constants[index]; break;
        case VAR_STATE: values[k] = s->d.x[index]; break;
        case VAR_DERIVATIVE: values[k] = derivative(s, index); break;
        default:
            return fail(s, "fmi3GetFloat64: valueReferences[%u] = %u is not the value reference of a Float64 "
                           "variable", (unsigned)k, (unsigned)valueReferences[k]);
        }
        if (!is_finite(values[k]))     /* only a computed value can be */
            return refuse(s, "fmi3GetFloat64: %s = %s is not finite (overflow: the states or inputs are too "
                             "large); the instance is unchanged", variable_name(kind, index),
                          number(values[k], a, sizeof a));
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues) {
    size_t k;
    char problem[MESSAGE_SIZE];
    GET_INSTANCE("fmi3SetFloat64", MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS
                 | MODE_STEP)
    SCALARS("fmi3SetFloat64")
    if (nValueReferences == 0) return fmi3OK;
    NOT_NULL(valueReferences, "fmi3SetFloat64", "valueReferences[]")
    NOT_NULL(values, "fmi3SetFloat64", "values[]")
    /* every value checked first: a refused call changes nothing */
    for (k = 0; k < nValueReferences; k++) {
        if (valueReferences[k] == VR_TIME)
            return fail(s, "fmi3SetFloat64: time is the independent variable: set by fmi3EnterInitializationMode, "
                           "fmi3SetTime (Model Exchange) or fmi3DoStep (Co-Simulation)");
        if (check_real(s, valueReferences[k], k, values[k], problem))
            return fail(s, "fmi3SetFloat64: %s", problem);
    }
    for (k = 0; k < nValueReferences; k++) set_real(s, valueReferences[k], values[k]);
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
    int m, j;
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
    j = dropped_state_not_zero(s, m);
    if (j >= 0)
        return fail(s, "fmi3SetInt32: n_modes = %d (accepted range 0 .. %d) would drop flexible mode %d, "
                       "whose state %s = %s is not 0 (the states of a dropped mode are held at 0; value "
                       "not taken)", m, FLEXSAT_N_FLEXIBLE, j / 2 - FLEXSAT_N_RIGID + 1,
                    flexsat_state_names[j], number(s->d.x[j], a, sizeof a));
    s->d.n_modes = m;
    use_n_modes(s);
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

/* the FMU states' memory (see the core) */
static void *allocate_zeroed(Instance *s, size_t size) {
    (void)s;
    return calloc(1, size);
}

static void release(Instance *s, void *p) {
    (void)s;
    free(p);
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    char problem[MESSAGE_SIZE];
    GET_INSTANCE("fmi3GetFMUState", MODE_ANY)
    NOT_NULL(FMUState, "fmi3GetFMUState", "FMUState")
    if (save_state(s, FMUState, problem)) return fail(s, "fmi3GetFMUState: %s", problem);
    return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    char problem[MESSAGE_SIZE];
    GET_INSTANCE("fmi3SetFMUState", MODE_ANY)
    if (restore_state(s, FMUState, problem)) return fail(s, "fmi3SetFMUState: %s", problem);
    return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    char problem[MESSAGE_SIZE];
    GET_INSTANCE("fmi3FreeFMUState", MODE_ANY)
    NOT_NULL(FMUState, "fmi3FreeFMUState", "FMUState")
    if (free_state(s, FMUState, problem)) return fail(s, "fmi3FreeFMUState: %s", problem);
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
fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size) {
    SavedState *p;
    GET_INSTANCE("fmi3SerializeFMUState", MODE_ANY)
    p = saved_of(FMUState);
    if (!p) return fail(s, "fmi3SerializeFMUState: FMUState is not an FMU state of this FMU");
    NOT_NULL(serializedState, "fmi3SerializeFMUState", "serializedState")
    if (size != SERIAL_SIZE)
        return fail(s, "fmi3SerializeFMUState: size = %u, but a serialized state has %u bytes "
                       "(fmi3SerializedFMUStateSize)", (unsigned)size, (unsigned)SERIAL_SIZE);
    serialize_state(p, (unsigned char *)serializedState);
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    const unsigned char *in = (const unsigned char *)serializedState;
    SavedState decoded;
    char problem[MESSAGE_SIZE];
    GET_INSTANCE("fmi3DeserializeFMUState", MODE_ANY)
    NOT_NULL(serializedState, "fmi3DeserializeFMUState", "serializedState")
    NOT_NULL(FMUState, "fmi3DeserializeFMUState", "FMUState")
    if (deserialize_state(in, size, &decoded, problem)) return fail(s, "fmi3DeserializeFMUState: %s", problem);
    if (store_state(s, FMUState, &decoded, problem)) return fail(s, "fmi3DeserializeFMUState: %s", problem);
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
    set_states(s, continuousStates);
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
    char problem[MESSAGE_SIZE];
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
    switch (do_step(s, currentCommunicationPoint, communicationStepSize, problem)) {
    case STEP_BAD: return fail(s, "fmi3DoStep: %s", problem);
    case STEP_OVERFLOW: return refuse(s, "fmi3DoStep: %s", problem);
    default: break;
    }
    *lastSuccessfulTime = s->d.time;
    return fmi3OK;
}
