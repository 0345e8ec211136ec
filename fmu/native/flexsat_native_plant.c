/*
 * flexsat native plant FMU: FMI 2.0 Model Exchange and Co-Simulation in C.
 *
 * The truncated modal model of a satellite with flexible booms (statespace.plant: the
 * paper's double-beam satellite, or a general one's three-axis plant): states in pairs
 * (q_j, dq_j), one 2x2 block per mode,
 *
 *     d/dt [q_j, dq_j] = [[0, 1], [-w_j^2, -2 zeta w_j]] [q_j, dq_j] + [0, b_j . u],
 *
 * rigid-body blocks (w_j = 0, undamped) first; outputs y = C x (D = 0).
 *
 * n_modes (fixed parameter, 0 .. N, start N: the N flexible modes this FMU is compiled with) keeps
 * the rigid-body blocks and the first n_modes flexible ones: exactly statespace.plant.truncate(plant,
 * n_modes).  The dropped blocks stay in the state vector (Model Exchange: still 2 (rigid + N)
 * continuous states), with derivatives 0 and states held at 0: no output reads them, no input
 * reaches them (zero output gains and zero step factors in the instance, so the per-step loops are
 * those of n_modes = N); fmi2SetContinuousStates stores 0 for them whatever it is given (a solver's
 * perturbation has no effect), a start value other than 0 for one of them is refused, and so is an
 * n_modes that would drop a mode whose state is not 0.
 *
 * - Model Exchange: fmi2GetDerivatives returns the modal first-order ODE
 *   above, for the importer's own solver.
 * - Co-Simulation: fmi2DoStep steps every block exactly with the input held
 *   over the step (zero-order hold) in closed form, for any step size; the
 *   factors are those of statespace.discretization.zoh_blocks (with the
 *   cancellation-free 1 - Phi_11), cached for the last step size and zeta.
 *
 * Everything that depends on the satellite (modal data, value references,
 * variable names, GUID) comes from the generated header modal_data.h; this
 * file is the same for every FMU.  The model (the instance, outputs, derivatives,
 * the zero-order hold, the truncation to n_modes, the checks of a value or an FMU
 * state, the serialization) is flexsat_native_plant_core.h, shared with the FMI
 * 3.0 build (flexsat_native_plant_fmi3.c); this file is the FMI 2.0 API layer on
 * it.  Plain C99 (stdlib, string, math, float, stdio,
 * stdarg), no global or static mutable data: every instance owns its data,
 * allocated with the importer's allocateMemory/freeMemory.
 *
 * Robustness: every function checks its instance, its arguments and the
 * calling sequence (FMI 2.0 state machine); a failure is logged (the
 * message names the function, the variable and the value) and returns
 * fmi2Error, after which the instance is in its error state (FMI 2.0:
 * only fmi2Get*, FMU state functions, fmi2Reset and fmi2FreeInstance are
 * then allowed; fmi2SetFMUstate restores a saved state).  A value refused
 * by fmi2SetReal is not taken.
 *
 * Overflow: no call answers fmi2OK with a non-finite number.  A step whose
 * exact zero-order-hold factors are not finite (a communication step too
 * large for a mode: the rigid-body factor h^2/2 overflows past 1.3e154 s),
 * a step after which a state or the time would not be finite, and a read of
 * an output or a derivative that is not finite (states too large for the
 * output or derivative gains) are refused with fmi2Error and a logged
 * message, and leave the instance exactly as it was before the call: its
 * time, states and mode (not the error state), so that the importer can
 * retry with a smaller step or restore an FMU state.
 *
 * Calling sequence (FMI 2.0 state machine, the masks of the Reference FMUs): instantiated ->
 * initialization mode -> event mode <-> continuous-time mode (Model Exchange) or step complete
 * (Co-Simulation) -> terminated; fmi2Reset returns to instantiated from any state.  Inputs can be
 * set in every state but terminated and error; zeta (tunable) before and during initialization,
 * in event mode and between steps; n_modes (fixed) and the states' start values before and during
 * initialization only.
 * Outputs (C x) and derivatives are computed when read, so they are readable in initialization
 * mode.  fmi2DoStep accepts any currentCommunicationPoint (the plant is time-invariant; the
 * time becomes currentCommunicationPoint + communicationStepSize).
 *
 * FMU states: a copy of the evolving data (mode, n_modes, time, zeta, inputs, states) allocated with
 * allocateMemory; serialized as a flat buffer (magic, version 2, byte-order mark, size, number of
 * states, interface type, mode, n_modes, GUID, then the doubles: time, zeta, inputs, states), checked
 * when deserialized (only version 2 is read).
 *
 * Build a binary FMU without a function prefix (flexsat_native_plant_core.h and modal_data.h beside this file):
 *     cc -std=c99 -O2 -shared -fPIC -fvisibility=hidden flexsat_native_plant.c -lm
 * For static linking of several FMUs define FMI2_FUNCTION_PREFIX, e.g.
 *     -DFMI2_FUNCTION_PREFIX=<modelIdentifier>_
 */

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "modal_data.h"

#define INSTANCE_MAGIC 0x464c5853u  /* "FLXS" */
#define STATE_MAGIC 0x464c5854u     /* "FLXT" */
#define SERIAL_MAGIC "FLXNATS"      /* 8 bytes with its NUL */
#define SERIAL_VERSION 2u          /* 2: n_modes in the header */
/* the words of this FMI version in the core's messages */
#define FMI_PREFIX "fmi2"
#define REAL_NAME "Real"
#define INTEGER_NAME "Integer"
#define VR_NAME "vr"
#define STEP_WHEN "between steps"
#define SERIAL_FMU_NAME "flexsat native FMU"
#define STATE_NAME "FMUstate"
#define TOKEN_NAME "guid"
#define STEP_MODE_NAME "step complete"
#define ERROR_STATE_NAME "error state (after an earlier fmi2Error: only fmi2Get*, FMU states, " \
                         "fmi2Reset and fmi2FreeInstance are allowed)"

/* what an instance keeps of the importer's callbacks */
typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocate;
    fmi2CallbackFreeMemory release;
    fmi2ComponentEnvironment environment;
} Callbacks;

/* the instance, the model and the FMU state: shared with the FMI 3.0 build */
#include "flexsat_native_plant_core.h"

/* -- logging ------------------------------------------------------------------ */

/* `text` with '%' and '#' doubled: the logger treats the message as a format string
 * (printf and the FMI #<type><vr># references). */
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
    emit(s->callbacks.logger, s->callbacks.environment, s->name, fmi2OK, "logCalls", format, args);
    va_end(args);
}

/* Log an error, enter the error state, return fmi2Error. */
static fmi2Status fail(Instance *s, const char *format, ...) {
    va_list args;
    s->d.mode = MODE_ERROR;
    if (s->log_errors) {
        va_start(args, format);
        emit(s->callbacks.logger, s->callbacks.environment, s->name, fmi2Error, "logStatusError", format, args);
        va_end(args);
    }
    return fmi2Error;
}

/* Log an error and return fmi2Error, leaving the instance as it was (no error state): a call refused
 * because its result would overflow, which the importer can retry differently. */
static fmi2Status refuse(Instance *s, const char *format, ...) {
    va_list args;
    if (s->log_errors) {
        va_start(args, format);
        emit(s->callbacks.logger, s->callbacks.environment, s->name, fmi2Error, "logStatusError", format, args);
        va_end(args);
    }
    return fmi2Error;
}

/* Log a warning (category logStatusWarning) and return fmi2Warning: the call did its work. */
static fmi2Status warn(Instance *s, const char *format, ...) {
    va_list args;
    if (s->log_warnings) {
        va_start(args, format);
        emit(s->callbacks.logger, s->callbacks.environment, s->name, fmi2Warning, "logStatusWarning", format, args);
        va_end(args);
    }
    return fmi2Warning;
}

/* Return fmi2Discard, leaving the instance as it was: a status the slave cannot provide (FMI 2.0, 2.1.3:
 * "fmi2Discard is returned also if the slave is not able to return the required status information");
 * the message is logged in debug mode only (loggingOn), category logStatusDiscard. */
static fmi2Status discard(Instance *s, const char *format, ...) {
    va_list args;
    if (s->logging_on && s->log_discards) {
        va_start(args, format);
        emit(s->callbacks.logger, s->callbacks.environment, s->name, fmi2Discard, "logStatusDiscard", format, args);
        va_end(args);
    }
    return fmi2Discard;
}

/* The instance of a call, checked (the instance, its interface type, the calling sequence): a failure is
 * logged and returns fmi2Error (and enters the error state, but for a pointer that is not an instance). */
#define GET_INSTANCE(function, modes) GET_TYPED_INSTANCE(function, -1, modes)

/* a Model Exchange (TYPE_ME) or Co-Simulation (TYPE_CS) function */
#define GET_TYPED_INSTANCE(function, type, modes)                                        \
    char sequence_problem[MESSAGE_SIZE];                                                 \
    Instance *s = instance_of(c);                                                        \
    if (!s) return fmi2Error;                                                            \
    log_call(s, "%s", function);                                                         \
    if (call_problem(s, function, type, modes, sequence_problem)) return fail(s, "%s", sequence_problem);

#define NOT_NULL(pointer, function, what)                                          \
    if (!(pointer)) return fail(s, "%s: %s must not be NULL", function, what);

/* -- FMI 2.0: platform, version, logging ------------------------------------------ */

const char *fmi2GetTypesPlatform(void) {
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void) {
    return fmi2Version;
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    size_t k;
    int errors, calls, warnings, discards, unknown = 0;
    GET_INSTANCE("fmi2SetDebugLogging", MODE_ANY)
    if (nCategories > 0 && !categories) return fail(s, "fmi2SetDebugLogging: categories must not be NULL");
    if (nCategories == 0) {
        s->logging_on = loggingOn ? 1 : 0;
        s->log_calls = s->logging_on;
        s->log_errors = s->log_warnings = s->log_discards = 1;
        return fmi2OK;
    }
    errors = s->log_errors;
    calls = s->log_calls;
    warnings = s->log_warnings;
    discards = s->log_discards;
    for (k = 0; k < nCategories; k++) {
        const char *name = categories[k];
        if (!name) return fail(s, "fmi2SetDebugLogging: categories[%u] is NULL", (unsigned)k);
        if (strcmp(name, "logStatusError") == 0) errors = loggingOn ? 1 : 0;
        else if (strcmp(name, "logStatusWarning") == 0) warnings = loggingOn ? 1 : 0;
        else if (strcmp(name, "logStatusDiscard") == 0) discards = loggingOn ? 1 : 0;
        else if (strcmp(name, "logCalls") == 0) calls = loggingOn ? 1 : 0;
        else if (strcmp(name, "logAll") == 0) errors = calls = warnings = discards = loggingOn ? 1 : 0;
        else unknown = 1;          /* warned about below, once the known ones are taken */
    }
    s->log_errors = errors;
    s->log_calls = calls;
    s->log_warnings = warnings;
    s->log_discards = discards;
    if (loggingOn) s->logging_on = 1;
    if (unknown) {
        for (k = 0; k < nCategories; k++) {
            const char *name = categories[k];
            if (strcmp(name, "logStatusError") && strcmp(name, "logStatusWarning") && strcmp(name, "logStatusDiscard")
                    && strcmp(name, "logCalls") && strcmp(name, "logAll"))
                warn(s, "fmi2SetDebugLogging: unknown log category \"%s\" ignored (known: logStatusError, "
                        "logStatusWarning, logStatusDiscard, logCalls, logAll)", name);
        }
        return fmi2Warning;
    }
    return fmi2OK;
}

/* -- creation and destruction ------------------------------------------------------ */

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
    if (fmuType != fmi2ModelExchange && fmuType != fmi2CoSimulation) {
        instantiate_error(functions, instanceName, "fmi2Instantiate: fmuType = %d is neither fmi2ModelExchange "
                          "(0) nor fmi2CoSimulation (1)", (int)fmuType);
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
    s->callbacks.logger = functions->logger;
    s->callbacks.allocate = functions->allocateMemory;
    s->callbacks.release = functions->freeMemory;
    s->callbacks.environment = functions->componentEnvironment;
    init_instance(s, fmuType == fmi2ModelExchange ? TYPE_ME : TYPE_CS, loggingOn);
    log_call(s, "fmi2Instantiate: %s instance of %s", fmuType == fmi2ModelExchange ? "Model Exchange"
             : "Co-Simulation", FLEXSAT_MODEL_IDENTIFIER);
    return s;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *s = instance_of(c);
    fmi2CallbackFreeMemory release;
    if (!s) return;
    log_call(s, "fmi2FreeInstance");
    release = s->callbacks.release;
    s->magic = FREED_MAGIC;
    release(s->name);
    release(s);
}

/* -- initialization, termination, reset -------------------------------------------------- */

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
    char a[40];
    GET_INSTANCE("fmi2ExitInitializationMode", MODE_INITIALIZATION)
    /* fmi2SetReal never takes a bad value; checked again for a state set by fmi2SetFMUstate */
    if (!zeta_in_range(s->d.zeta))
        return fail(s, "fmi2ExitInitializationMode: zeta = %s out of range [0, 1)", number(s->d.zeta, a, sizeof a));
    s->d.mode = s->type == TYPE_ME ? MODE_EVENT : MODE_STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    GET_INSTANCE("fmi2Terminate", MODE_EVENT | MODE_CONTINUOUS | MODE_STEP)
    s->d.mode = MODE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    GET_INSTANCE("fmi2Reset", MODE_ANY)
    set_start_values(s);
    use_n_modes(s);
    s->d.mode = MODE_INSTANTIATED;
    return fmi2OK;
}

/* -- getting and setting values ----------------------------------------------------------- */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    size_t k;
    int index, kind;
    char a[40];
    int every_output = 0;    /* s->y holds every output of the present states */
    GET_INSTANCE("fmi2GetReal", MODE_READABLE)
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2GetReal", "vr[]")
    NOT_NULL(value, "fmi2GetReal", "value[]")
    /* the usual call, several outputs only: every output at once, then copied (a value that is not
     * finite is reported by the general loop below) */
    if (4 * nvr >= (size_t)NY) {
        for (k = 0; k < nvr; k++)
            if (vr[k] - FLEXSAT_VR_OUTPUT0 >= (fmi2ValueReference)NY) break;
        if (k == nvr) {
            all_outputs(s);
            every_output = 1;
            for (k = 0; k < nvr; k++) {
                value[k] = s->y[vr[k] - FLEXSAT_VR_OUTPUT0];
                if (!is_finite(value[k])) break;
            }
            if (k == nvr) return fmi2OK;
        }
    }
    for (k = 0; k < nvr; k++) {
        kind = variable_kind(vr[k], &index);
        switch (kind) {
        case VAR_ZETA: value[k] = s->d.zeta; break;
        case VAR_INPUT: value[k] = s->d.u[index]; break;
        case VAR_OUTPUT:
            /* several outputs read (the importer's usual call): all of them at once, the same values */
            if (!every_output && 4 * (nvr - k) >= (size_t)NY) {
                all_outputs(s);
                every_output = 1;
            }
            value[k] = every_output ? s->y[index] : output(s, index);
            break;
        case VAR_CONSTANT: value[k] = flexsat_real_constants[index]; break;
        case VAR_STATE: value[k] = s->d.x[index]; break;
        case VAR_DERIVATIVE: value[k] = derivative(s, index); break;
        default:
            return fail(s, "fmi2GetReal: vr[%u] = %u is not the value reference of a Real variable",
                        (unsigned)k, (unsigned)vr[k]);
        }
        if (!is_finite(value[k]))     /* only a computed value can be: inputs, zeta and states are finite */
            return refuse(s, "fmi2GetReal: %s = %s is not finite (overflow: %s); the instance is unchanged",
                          variable_name(kind, index), number(value[k], a, sizeof a),
                          kind == VAR_OUTPUT ? "the states are too large for its gains"
                                             : "the states or inputs are too large");
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    size_t k;
    GET_INSTANCE("fmi2GetInteger", MODE_READABLE)
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2GetInteger", "vr[]")
    NOT_NULL(value, "fmi2GetInteger", "value[]")
    for (k = 0; k < nvr; k++) {
        if (vr[k] != FLEXSAT_VR_N_MODES)
            return fail(s, "fmi2GetInteger: vr[%u] = %u is not the value reference of an Integer variable",
                        (unsigned)k, (unsigned)vr[k]);
        value[k] = s->d.n_modes;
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

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    size_t k;
    char problem[MESSAGE_SIZE];
    GET_INSTANCE("fmi2SetReal", MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS
                 | MODE_STEP)
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2SetReal", "vr[]")
    NOT_NULL(value, "fmi2SetReal", "value[]")
    /* the usual call, finite inputs only (allowed in every mode here): checked, then taken */
    for (k = 0; k < nvr; k++)
        if (vr[k] - FLEXSAT_VR_INPUT0 >= (fmi2ValueReference)NU || !is_finite(value[k])) break;
    if (k == nvr) {
        for (k = 0; k < nvr; k++) s->d.u[vr[k] - FLEXSAT_VR_INPUT0] = value[k];
        return fmi2OK;
    }
    /* any other: check every value first, a refused call changes nothing */
    for (k = 0; k < nvr; k++)
        if (check_real(s, vr[k], k, value[k], problem)) return fail(s, "fmi2SetReal: %s", problem);
    for (k = 0; k < nvr; k++) set_real(s, vr[k], value[k]);
    return fmi2OK;
}

/* n_modes, the only Integer: a fixed parameter, set before or during initialization; every value is
 * checked before one is taken (a refused call changes nothing). */
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    size_t k;
    int m, j;
    char a[40];
    GET_INSTANCE("fmi2SetInteger", MODE_ANY & ~MODE_ERROR)
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2SetInteger", "vr[]")
    NOT_NULL(value, "fmi2SetInteger", "value[]")
    for (k = 0; k < nvr; k++) {
        if (vr[k] != FLEXSAT_VR_N_MODES)
            return fail(s, "fmi2SetInteger: vr[%u] = %u is not the value reference of an Integer variable",
                        (unsigned)k, (unsigned)vr[k]);
        if (!(s->d.mode & (MODE_INSTANTIATED | MODE_INITIALIZATION)))
            return fail(s, "fmi2SetInteger: n_modes = %d: n_modes is a fixed parameter (accepted range 0 .. %d): "
                           "it can be set only before or during initialization, not in %s (value not taken)",
                        (int)value[k], FLEXSAT_N_FLEXIBLE, mode_name(s->d.mode));
        if (value[k] < 0 || value[k] > FLEXSAT_N_FLEXIBLE)
            return fail(s, "fmi2SetInteger: n_modes = %d out of range 0 .. %d (flexible modes kept, of the %d "
                           "this FMU is compiled with; value not taken)", (int)value[k], FLEXSAT_N_FLEXIBLE,
                        FLEXSAT_N_FLEXIBLE);
    }
    m = (int)value[nvr - 1];      /* the last one given is the one that holds */
    j = dropped_state_not_zero(s, m);
    if (j >= 0)
        return fail(s, "fmi2SetInteger: n_modes = %d (accepted range 0 .. %d) would drop flexible mode %d, "
                       "whose state %s = %s is not 0 (the states of a dropped mode are held at 0; value "
                       "not taken)", m, FLEXSAT_N_FLEXIBLE, j / 2 - FLEXSAT_N_RIGID + 1,
                    flexsat_state_names[j], number(s->d.x[j], a, sizeof a));
    s->d.n_modes = m;
    use_n_modes(s);
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    GET_INSTANCE("fmi2SetBoolean", MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_EVENT | MODE_STEP)
    (void)value;
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2SetBoolean", "vr[]")
    return fail(s, "fmi2SetBoolean: vr[0] = %u: this FMU has no Boolean variables", (unsigned)vr[0]);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    GET_INSTANCE("fmi2SetString", MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_EVENT | MODE_STEP)
    (void)value;
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2SetString", "vr[]")
    return fail(s, "fmi2SetString: vr[0] = %u: this FMU has no String variables", (unsigned)vr[0]);
}

/* -- FMU state ----------------------------------------------------------------------------- */

/* the FMU states' memory (see the core) */
static void *allocate_zeroed(Instance *s, size_t size) {
    return s->callbacks.allocate(1, size);
}

static void release(Instance *s, void *p) {
    s->callbacks.release(p);
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    char problem[MESSAGE_SIZE];
    GET_INSTANCE("fmi2GetFMUstate", MODE_ANY)
    NOT_NULL(FMUstate, "fmi2GetFMUstate", "FMUstate")
    if (save_state(s, FMUstate, problem)) return fail(s, "fmi2GetFMUstate: %s", problem);
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    char problem[MESSAGE_SIZE];
    GET_INSTANCE("fmi2SetFMUstate", MODE_ANY)
    if (restore_state(s, FMUstate, problem)) return fail(s, "fmi2SetFMUstate: %s", problem);
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    char problem[MESSAGE_SIZE];
    GET_INSTANCE("fmi2FreeFMUstate", MODE_ANY)
    NOT_NULL(FMUstate, "fmi2FreeFMUstate", "FMUstate")
    if (free_state(s, FMUstate, problem)) return fail(s, "fmi2FreeFMUstate: %s", problem);
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    GET_INSTANCE("fmi2SerializedFMUstateSize", MODE_ANY)
    NOT_NULL(size, "fmi2SerializedFMUstateSize", "size")
    if (!saved_of(FMUstate)) return fail(s, "fmi2SerializedFMUstateSize: FMUstate is not an FMU state of this FMU");
    *size = SERIAL_SIZE;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    SavedState *p;
    GET_INSTANCE("fmi2SerializeFMUstate", MODE_ANY)
    p = saved_of(FMUstate);
    if (!p) return fail(s, "fmi2SerializeFMUstate: FMUstate is not an FMU state of this FMU");
    NOT_NULL(serializedState, "fmi2SerializeFMUstate", "serializedState")
    if (size != SERIAL_SIZE)
        return fail(s, "fmi2SerializeFMUstate: size = %u, but a serialized state has %u bytes "
                       "(fmi2SerializedFMUstateSize)", (unsigned)size, (unsigned)SERIAL_SIZE);
    serialize_state(p, (unsigned char *)serializedState);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    const unsigned char *in = (const unsigned char *)serializedState;
    SavedState decoded;
    char problem[MESSAGE_SIZE];
    GET_INSTANCE("fmi2DeSerializeFMUstate", MODE_ANY)
    NOT_NULL(serializedState, "fmi2DeSerializeFMUstate", "serializedState")
    NOT_NULL(FMUstate, "fmi2DeSerializeFMUstate", "FMUstate")
    if (deserialize_state(in, size, &decoded, problem)) return fail(s, "fmi2DeSerializeFMUstate: %s", problem);
    if (store_state(s, FMUstate, &decoded, problem)) return fail(s, "fmi2DeSerializeFMUstate: %s", problem);
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    GET_INSTANCE("fmi2GetDirectionalDerivative", MODE_ANY)
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return fail(s, "fmi2GetDirectionalDerivative: not provided by this FMU (providesDirectionalDerivative = "
                   "false)");
}

/* -- Model Exchange ------------------------------------------------------------------------- */

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    GET_TYPED_INSTANCE("fmi2EnterEventMode", TYPE_ME, MODE_EVENT | MODE_CONTINUOUS)
    s->d.mode = MODE_EVENT;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo) {
    GET_TYPED_INSTANCE("fmi2NewDiscreteStates", TYPE_ME, MODE_EVENT)
    NOT_NULL(eventInfo, "fmi2NewDiscreteStates", "eventInfo")
    eventInfo->newDiscreteStatesNeeded = fmi2False;
    eventInfo->terminateSimulation = fmi2False;
    eventInfo->nominalsOfContinuousStatesChanged = fmi2False;
    eventInfo->valuesOfContinuousStatesChanged = fmi2False;
    eventInfo->nextEventTimeDefined = fmi2False;
    eventInfo->nextEventTime = 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    GET_TYPED_INSTANCE("fmi2EnterContinuousTimeMode", TYPE_ME, MODE_EVENT)
    s->d.mode = MODE_CONTINUOUS;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    GET_TYPED_INSTANCE("fmi2CompletedIntegratorStep", TYPE_ME, MODE_CONTINUOUS)
    (void)noSetFMUStatePriorToCurrentPoint;
    NOT_NULL(enterEventMode, "fmi2CompletedIntegratorStep", "enterEventMode")
    NOT_NULL(terminateSimulation, "fmi2CompletedIntegratorStep", "terminateSimulation")
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    char a[40];
    GET_TYPED_INSTANCE("fmi2SetTime", TYPE_ME, MODE_EVENT | MODE_CONTINUOUS)
    if (!is_finite(time)) return fail(s, "fmi2SetTime: time = %s must be a finite number", number(time, a, sizeof a));
    s->d.time = time;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    size_t k;
    char a[40];
    GET_TYPED_INSTANCE("fmi2SetContinuousStates", TYPE_ME, MODE_CONTINUOUS)
    if (nx != NX) return fail(s, "fmi2SetContinuousStates: nx = %u, this FMU has %u continuous states",
                              (unsigned)nx, (unsigned)NX);
    NOT_NULL(x, "fmi2SetContinuousStates", "x[]")
    for (k = 0; k < nx; k++)
        if (!is_finite(x[k]))
            return fail(s, "fmi2SetContinuousStates: x[%u] (%s) = %s must be a finite number (states not taken)",
                        (unsigned)k, flexsat_state_names[k], number(x[k], a, sizeof a));
    set_states(s, x);
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    size_t k;
    char a[40];
    GET_TYPED_INSTANCE("fmi2GetDerivatives", TYPE_ME, MODE_ME_READABLE)
    if (nx != NX) return fail(s, "fmi2GetDerivatives: nx = %u, this FMU has %u continuous states",
                              (unsigned)nx, (unsigned)NX);
    NOT_NULL(derivatives, "fmi2GetDerivatives", "derivatives[]")
    for (k = 0; k < nx; k++) {
        derivatives[k] = derivative(s, (int)k);
        if (!is_finite(derivatives[k]))
            return refuse(s, "fmi2GetDerivatives: %s = %s is not finite (overflow: the states or inputs are "
                             "too large); the instance is unchanged", flexsat_derivative_names[k],
                          number(derivatives[k], a, sizeof a));
    }
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    GET_TYPED_INSTANCE("fmi2GetEventIndicators", TYPE_ME, MODE_ME_READABLE)
    (void)eventIndicators;
    if (ni != 0) return fail(s, "fmi2GetEventIndicators: ni = %u, this FMU has no event indicators", (unsigned)ni);
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    size_t k;
    GET_TYPED_INSTANCE("fmi2GetContinuousStates", TYPE_ME, MODE_ME_READABLE)
    if (nx != NX) return fail(s, "fmi2GetContinuousStates: nx = %u, this FMU has %u continuous states",
                              (unsigned)nx, (unsigned)NX);
    NOT_NULL(x, "fmi2GetContinuousStates", "x[]")
    for (k = 0; k < nx; k++) x[k] = s->d.x[k];
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    size_t k;
    GET_TYPED_INSTANCE("fmi2GetNominalsOfContinuousStates", TYPE_ME,
                       MODE_INSTANTIATED | MODE_ME_READABLE)
    if (nx != NX) return fail(s, "fmi2GetNominalsOfContinuousStates: nx = %u, this FMU has %u continuous states",
                              (unsigned)nx, (unsigned)NX);
    NOT_NULL(x_nominal, "fmi2GetNominalsOfContinuousStates", "x_nominal[]")
    for (k = 0; k < nx; k++) x_nominal[k] = flexsat_nominal[k];
    return fmi2OK;
}

/* -- Co-Simulation -------------------------------------------------------------------------- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    GET_TYPED_INSTANCE("fmi2SetRealInputDerivatives", TYPE_CS, MODE_ANY)
    (void)vr; (void)order; (void)value;
    if (nvr == 0) return fmi2OK;
    return fail(s, "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs = false: inputs are "
                   "held over each step)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    GET_TYPED_INSTANCE("fmi2GetRealOutputDerivatives", TYPE_CS, MODE_ANY)
    (void)vr; (void)order; (void)value;
    if (nvr == 0) return fmi2OK;
    return fail(s, "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder = 0)");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    char problem[MESSAGE_SIZE];
    GET_TYPED_INSTANCE("fmi2DoStep", TYPE_CS, MODE_STEP)
    (void)noSetFMUStatePriorToCurrentPoint;
    switch (do_step(s, currentCommunicationPoint, communicationStepSize, problem)) {
    case STEP_BAD: return fail(s, "fmi2DoStep: %s", problem);
    case STEP_OVERFLOW: return refuse(s, "fmi2DoStep: %s", problem);
    default: break;
    }
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    GET_TYPED_INSTANCE("fmi2CancelStep", TYPE_CS, MODE_ANY)
    return fail(s, "fmi2CancelStep: fmi2DoStep never returns fmi2Pending here: there is no step to cancel");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s_, fmi2Status *value) {
    GET_TYPED_INSTANCE("fmi2GetStatus", TYPE_CS, MODE_ANY)
    (void)value;
    return discard(s, "fmi2GetStatus: status kind %d is not provided (fmi2DoStep is synchronous, never "
                      "fmi2Pending)", (int)s_);
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s_, fmi2Real *value) {
    GET_TYPED_INSTANCE("fmi2GetRealStatus", TYPE_CS, MODE_STEP | MODE_TERMINATED)
    NOT_NULL(value, "fmi2GetRealStatus", "value")
    if (s_ != fmi2LastSuccessfulTime)
        return discard(s, "fmi2GetRealStatus: status kind %d is not provided (only fmi2LastSuccessfulTime)",
                       (int)s_);
    *value = s->d.time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s_, fmi2Integer *value) {
    GET_TYPED_INSTANCE("fmi2GetIntegerStatus", TYPE_CS, MODE_ANY)
    (void)value;
    return discard(s, "fmi2GetIntegerStatus: status kind %d is not provided (no Integer status)", (int)s_);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s_, fmi2Boolean *value) {
    GET_TYPED_INSTANCE("fmi2GetBooleanStatus", TYPE_CS, MODE_STEP | MODE_TERMINATED)
    NOT_NULL(value, "fmi2GetBooleanStatus", "value")
    if (s_ != fmi2Terminated)
        return discard(s, "fmi2GetBooleanStatus: status kind %d is not provided (only fmi2Terminated)",
                       (int)s_);
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s_, fmi2String *value) {
    GET_TYPED_INSTANCE("fmi2GetStringStatus", TYPE_CS, MODE_ANY)
    (void)value;
    return discard(s, "fmi2GetStringStatus: status kind %d is not provided (fmi2DoStep is synchronous, never "
                      "fmi2Pending)", (int)s_);
}
