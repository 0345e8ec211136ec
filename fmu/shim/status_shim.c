/*
 * status_shim.c -- an FMI 2.0 co-simulation front end for a pythonfmu binary.
 *
 * pythonfmu 0.7.0 maps every Python exception to fmi2Fatal ("the model
 * computations are irreparably corrupted for all FMU instances") and has no
 * way for the slave to return fmi2Error.  This library is the FMU's binary
 * (binaries/<platform>/<modelIdentifier>.so); it loads the unmodified
 * pythonfmu binary shipped next to it (INNER_LIBRARY) and forwards every FMI
 * call to it, with one rule added:
 *
 *     the status of a call is the worst of the status the inner binary
 *     returns and the statuses of the messages the slave logged during it.
 *
 * A slave that meets bad input therefore logs its message with status
 * fmi2Error (Fmi2Slave.log(msg, Fmi2Status.error)) and returns normally; the
 * call returns fmi2Error, and the Python instance stays intact, so
 * fmi2FreeInstance / fmi2Reset / fmi2SetFMUstate behave as the standard asks.
 *
 * Logging: the inner binary always logs everything to the shim; the shim
 * forwards messages of status fmi2Error or worse always, and the others only
 * when the importer switched logging on (fmi2Instantiate's loggingOn or
 * fmi2SetDebugLogging, with its categories).  '%' in a message is doubled,
 * since the importer's logger treats the message as a format string.
 *
 * Lifetime: pythonfmu's binary cannot be unloaded (it has unique symbols),
 * so the shim pins itself too (RTLD_NODELETE) and keeps its state for the
 * process lifetime.  At process exit pythonfmu 0.7.0 releases its
 * interpreter state twice: the destructor of its static
 * std::shared_ptr<PyState> frees it, then its library destructor
 * (finalizePythonInterpreter: "pyState = nullptr") releases the destroyed
 * pointer again and writes into freed memory; the process may then abort at
 * exit ("corrupted double-linked list", seen when python-control is first
 * imported inside the FMU).  The shim registers an exit handler after
 * loading the binary -- so it runs before the binary's static destructors --
 * that calls finalizePythonInterpreter once while the state is valid; the
 * two later releases then find an empty pointer and do nothing.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#ifndef INNER_LIBRARY
#error "compile with -DINNER_LIBRARY=\"<file name of the pythonfmu binary>\""
#endif

/* ---------------------------------------------------------------- inner binary */

static pthread_mutex_t load_lock = PTHREAD_MUTEX_INITIALIZER;
static void *inner_handle = NULL;
static void *self_handle = NULL;
static void (*inner_finalize)(void) = NULL;    /* pythonfmu's finalizePythonInterpreter */

static void release_python_state(void)
{
    if (inner_finalize != NULL) inner_finalize();
}

#define INNER_FUNCTIONS(X) \
    X(fmi2Instantiate) X(fmi2FreeInstance) X(fmi2SetupExperiment) \
    X(fmi2EnterInitializationMode) X(fmi2ExitInitializationMode) X(fmi2Terminate) X(fmi2Reset) \
    X(fmi2GetReal) X(fmi2GetInteger) X(fmi2GetBoolean) X(fmi2GetString) \
    X(fmi2SetReal) X(fmi2SetInteger) X(fmi2SetBoolean) X(fmi2SetString) \
    X(fmi2GetFMUstate) X(fmi2SetFMUstate) X(fmi2FreeFMUstate) X(fmi2SerializedFMUstateSize) \
    X(fmi2SerializeFMUstate) X(fmi2DeSerializeFMUstate) X(fmi2GetDirectionalDerivative) \
    X(fmi2SetRealInputDerivatives) X(fmi2GetRealOutputDerivatives) X(fmi2DoStep) X(fmi2CancelStep) \
    X(fmi2GetStatus) X(fmi2GetRealStatus) X(fmi2GetIntegerStatus) X(fmi2GetBooleanStatus) \
    X(fmi2GetStringStatus)

static struct {
#define DECLARE(name) name##TYPE *name;
    INNER_FUNCTIONS(DECLARE)
#undef DECLARE
} inner;

/* Load the inner binary from this library's own folder; NULL on success, else a message (under load_lock). */
static const char *load_inner_locked(char *message, size_t size)
{
    Dl_info info;
    char path[4096];
    const char *slash;
    size_t folder;

    if (inner_handle != NULL) return NULL;
    if (dladdr((void *)&load_inner_locked, &info) == 0 || info.dli_fname == NULL) {
        snprintf(message, size, "status shim: cannot locate its own library file");
        return message;
    }
    slash = strrchr(info.dli_fname, '/');
    folder = slash ? (size_t)(slash - info.dli_fname) + 1 : 0;
    if (folder + strlen(INNER_LIBRARY) + 1 > sizeof path) {
        snprintf(message, size, "status shim: path too long");
        return message;
    }
    memcpy(path, info.dli_fname, folder);
    strcpy(path + folder, INNER_LIBRARY);
    if (self_handle == NULL) self_handle = dlopen(info.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
    void *handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (handle == NULL) {
        snprintf(message, size, "status shim: cannot load %s: %s", path, dlerror());
        return message;
    }
#define RESOLVE(name) \
    inner.name = (name##TYPE *)dlsym(handle, #name); \
    if (inner.name == NULL) { \
        snprintf(message, size, "status shim: %s lacks %s", path, #name); \
        dlclose(handle); \
        return message; \
    }
    INNER_FUNCTIONS(RESOLVE)
#undef RESOLVE
    *(void **)(&inner_finalize) = dlsym(handle, "finalizePythonInterpreter");
    if (inner_finalize != NULL) atexit(release_python_state);
    inner_handle = handle;
    return NULL;
}

static const char *load_inner(char *message, size_t size)
{
    const char *failure;
    pthread_mutex_lock(&load_lock);
    failure = load_inner_locked(message, size);
    pthread_mutex_unlock(&load_lock);
    return failure;
}

/* ---------------------------------------------------------------- instances */

typedef struct {
    fmi2Component inner;
    fmi2CallbackFunctions callbacks;        /* given to the inner binary: logger = shim_logger */
    fmi2CallbackLogger user_logger;
    fmi2ComponentEnvironment user_environment;
    fmi2Boolean logging_on;
    size_t n_categories;
    char **categories;
    fmi2Status logged;                      /* worst status logged during the current call */
} Shim;

static void free_categories(Shim *s)
{
    for (size_t i = 0; i < s->n_categories; i++) free(s->categories[i]);
    free(s->categories);
    s->categories = NULL;
    s->n_categories = 0;
}

static int category_enabled(const Shim *s, fmi2String category)
{
    if (s->n_categories == 0) return 1;
    if (category == NULL) return 0;
    for (size_t i = 0; i < s->n_categories; i++)
        if (strcmp(s->categories[i], category) == 0) return 1;
    return 0;
}

static void forward_message(Shim *s, fmi2String instanceName, fmi2Status status, fmi2String category,
                            fmi2String message)
{
    size_t n = 0, extra = 0;
    char *escaped;

    if (s->user_logger == NULL || message == NULL) return;
    for (const char *p = message; *p; p++, n++) extra += (*p == '%');
    escaped = (char *)malloc(n + extra + 1);
    if (escaped == NULL) return;
    char *q = escaped;
    for (const char *p = message; *p; p++) {
        *q++ = *p;
        if (*p == '%') *q++ = '%';
    }
    *q = '\0';
    s->user_logger(s->user_environment, instanceName, status, category, escaped);
    free(escaped);
}

static void shim_logger(fmi2ComponentEnvironment environment, fmi2String instanceName, fmi2Status status,
                        fmi2String category, fmi2String message, ...)
{
    Shim *s = (Shim *)environment;
    if (s == NULL) return;
    if (status > s->logged && status <= fmi2Fatal) s->logged = status;
    if (status >= fmi2Error || (s->logging_on && category_enabled(s, category)))
        forward_message(s, instanceName, status, category, message);
}

static fmi2Status finish(Shim *s, fmi2Status status)
{
    if (status >= fmi2Pending) return status;
    return s->logged > status ? s->logged : status;
}

#define SHIM(c) Shim *s = (Shim *)(c); if (s == NULL) return fmi2Error; s->logged = fmi2OK
#define FORWARD(call) return finish(s, inner.call)

/* ---------------------------------------------------------------- FMI 2.0 API */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    char message[4600];
    const char *failure = load_inner(message, sizeof message);
    Shim *s;

    if (failure != NULL) {
        if (functions != NULL && functions->logger != NULL)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
                              "%s", failure);
        return NULL;
    }
    s = (Shim *)calloc(1, sizeof(Shim));
    if (s == NULL) return NULL;
    if (functions != NULL) {
        s->user_logger = functions->logger;
        s->user_environment = functions->componentEnvironment;
        s->callbacks.allocateMemory = functions->allocateMemory;
        s->callbacks.freeMemory = functions->freeMemory;
        s->callbacks.stepFinished = functions->stepFinished;
    }
    s->callbacks.logger = shim_logger;
    s->callbacks.componentEnvironment = (fmi2ComponentEnvironment)s;
    s->logging_on = loggingOn;
    s->logged = fmi2OK;
    s->inner = inner.fmi2Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, &s->callbacks,
                                     visible, fmi2True);
    if (s->inner == NULL || s->logged >= fmi2Error) {
        if (s->inner != NULL) inner.fmi2FreeInstance(s->inner);
        free(s);
        return NULL;
    }
    return (fmi2Component)s;
}

void fmi2FreeInstance(fmi2Component c)
{
    Shim *s = (Shim *)c;
    if (s == NULL) return;
    inner.fmi2FreeInstance(s->inner);
    free_categories(s);
    free(s);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    SHIM(c);
    free_categories(s);
    s->logging_on = loggingOn;
    if (nCategories > 0 && categories != NULL) {
        s->categories = (char **)calloc(nCategories, sizeof(char *));
        if (s->categories == NULL) return fmi2Error;
        for (size_t i = 0; i < nCategories; i++) {
            const char *name = categories[i] ? categories[i] : "";
            s->categories[i] = (char *)malloc(strlen(name) + 1);
            if (s->categories[i] == NULL) return fmi2Error;
            strcpy(s->categories[i], name);
            s->n_categories = i + 1;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    SHIM(c);
    FORWARD(fmi2SetupExperiment(s->inner, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { SHIM(c); FORWARD(fmi2EnterInitializationMode(s->inner)); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { SHIM(c); FORWARD(fmi2ExitInitializationMode(s->inner)); }
fmi2Status fmi2Terminate(fmi2Component c) { SHIM(c); FORWARD(fmi2Terminate(s->inner)); }
fmi2Status fmi2Reset(fmi2Component c) { SHIM(c); FORWARD(fmi2Reset(s->inner)); }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{ SHIM(c); FORWARD(fmi2GetReal(s->inner, vr, nvr, value)); }
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{ SHIM(c); FORWARD(fmi2GetInteger(s->inner, vr, nvr, value)); }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{ SHIM(c); FORWARD(fmi2GetBoolean(s->inner, vr, nvr, value)); }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{ SHIM(c); FORWARD(fmi2GetString(s->inner, vr, nvr, value)); }
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{ SHIM(c); FORWARD(fmi2SetReal(s->inner, vr, nvr, value)); }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{ SHIM(c); FORWARD(fmi2SetInteger(s->inner, vr, nvr, value)); }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{ SHIM(c); FORWARD(fmi2SetBoolean(s->inner, vr, nvr, value)); }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{ SHIM(c); FORWARD(fmi2SetString(s->inner, vr, nvr, value)); }

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{ SHIM(c); FORWARD(fmi2GetFMUstate(s->inner, FMUstate)); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{ SHIM(c); FORWARD(fmi2SetFMUstate(s->inner, FMUstate)); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{ SHIM(c); FORWARD(fmi2FreeFMUstate(s->inner, FMUstate)); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{ SHIM(c); FORWARD(fmi2SerializedFMUstateSize(s->inner, FMUstate, size)); }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{ SHIM(c); FORWARD(fmi2SerializeFMUstate(s->inner, FMUstate, serializedState, size)); }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{ SHIM(c); FORWARD(fmi2DeSerializeFMUstate(s->inner, serializedState, size, FMUstate)); }

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{ SHIM(c); FORWARD(fmi2GetDirectionalDerivative(s->inner, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown)); }

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{ SHIM(c); FORWARD(fmi2SetRealInputDerivatives(s->inner, vr, nvr, order, value)); }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{ SHIM(c); FORWARD(fmi2GetRealOutputDerivatives(s->inner, vr, nvr, order, value)); }

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    SHIM(c);
    FORWARD(fmi2DoStep(s->inner, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint));
}
fmi2Status fmi2CancelStep(fmi2Component c) { SHIM(c); FORWARD(fmi2CancelStep(s->inner)); }

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *value)
{ SHIM(c); FORWARD(fmi2GetStatus(s->inner, k, value)); }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *value)
{ SHIM(c); FORWARD(fmi2GetRealStatus(s->inner, k, value)); }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *value)
{ SHIM(c); FORWARD(fmi2GetIntegerStatus(s->inner, k, value)); }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *value)
{ SHIM(c); FORWARD(fmi2GetBooleanStatus(s->inner, k, value)); }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *value)
{ SHIM(c); FORWARD(fmi2GetStringStatus(s->inner, k, value)); }
