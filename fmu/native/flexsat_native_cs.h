/*
 * flexsat_native_cs.h -- the instance, logging, modes and value checks shared by the native controller
 * and thruster FMUs (FMI 2.0 Co-Simulation; fmu/native_loop.py ships it in each FMU's sources/).
 *
 * The model file includes it after defining `Dynamic` (its evolving data: mode, time, the values v[NV]
 * and its own memory), NV, INSTANCE_MAGIC, STATE_MAGIC and the variable table of its generated header,
 * then defines the four hooks declared at the end, then includes flexsat_native_cs_api.h (the FMI 2.0
 * functions).  One text for both FMUs: a fix to the FMI layer reaches both.
 */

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

/* -- what the model file defines (after including this header), called by flexsat_native_cs_api.h ---- */

/* The value of calculated or output variable `k` at the current point; 0, or 1 if it is not finite. */
static int compute(const Instance *s, int k, double *value);
/* fmi2OK, or the error status (logged, naming the parameter) of a parameter out of its range. */
static fmi2Status check_parameters(Instance *s, const char *function);
/* The model's memory at its initial state (at instantiation, reset and exit from initialization). */
static void reset_memory(Instance *s);
/* One communication step of size h from t: fmi2OK, or the refusal (the instance unchanged). */
static fmi2Status step(Instance *s, double t, double h);

static void set_start_values(Instance *s) {
    int k;
    s->d.time = 0.0;
    for (k = 0; k < NV; k++) s->d.v[k] = flexsat_variables[k].start;
    reset_memory(s);
}
