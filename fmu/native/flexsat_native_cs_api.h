/*
 * flexsat_native_cs_api.h -- the FMI 2.0 Co-Simulation functions of the native controller and thruster
 * FMUs, on the instance of flexsat_native_cs.h and the model's four hooks (compute, check_parameters,
 * reset_memory, step).  Included at the end of each model file; shipped in each FMU's sources/.
 */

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
