/*
 * python_host.c -- a C importer of the pythonfmu FMUs (flexsat_plant, _controller, _thruster) with no
 * Python in the process: the status shim must bring the FMU's Python runtime itself
 * (fmu/shim/status_shim.c, "Python runtime").  Used by tests/test_fmu_c_host.py.
 *
 *   python_host LIBRARY RESOURCES GUID STEPS DT PARAMETERS INPUTS SWITCH OUTPUTS
 *
 * LIBRARY    binaries/<platform>/<modelIdentifier>.so of the extracted FMU
 * RESOURCES  the fmuResourceLocation passed to fmi2Instantiate (a file:// URI)
 * GUID       the guid of its modelDescription.xml
 * STEPS, DT  fmi2DoStep calls of DT seconds from t = 0
 * PARAMETERS "vr=value,..." Real values set in initialization mode, or "-"
 * INPUTS     "vr=value,..." Real inputs set before every step, or "-"; each value's sign flips every
 *            SWITCH steps (SWITCH 0: constant), so the input of step k is exactly +-value
 * OUTPUTS    "vr,vr,..." Real outputs read after every step
 *
 * Prints, to stdout:
 *   python_in_process 0|1        before fmi2Instantiate, then after it (Linux: is a libpython mapped?)
 *   environment NAME VALUE       PYTHONHOME and PYTHONPATH after fmi2Instantiate ("(unset)" if unset):
 *                                the shim sets them only while it starts Python
 *   log STATUS CATEGORY MESSAGE  every message the FMU logs
 *   y K T Y0 Y1 ...              the outputs after step K (1-based), at time T, %.17g
 *   instantiate NULL             when fmi2Instantiate refuses (exit status 2)
 *   freed after status S         when a call returned S != fmi2OK: the instance was freed (exit 4)
 * Exit status 0 when every call returned fmi2OK; 2 when fmi2Instantiate returned NULL; 3 bad
 * arguments or a missing FMI function; 4 a call that did not return fmi2OK (the host frees the
 * instance, then exits).
 *
 * Compile: cc -std=c99 -Wall -Wextra -pedantic -Werror -I<fmi2 headers> -o python_host python_host.c -ldl
 */
#define _POSIX_C_SOURCE 200809L

#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define MAX_VARIABLES 64

typedef struct {
    size_t n;
    fmi2ValueReference vr[MAX_VARIABLES];
    double value[MAX_VARIABLES];
} List;

static void logger(fmi2ComponentEnvironment environment, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    va_list args;
    (void)environment;
    (void)instance;
    printf("log %d %s ", (int)status, category ? category : "?");
    va_start(args, message);
    vprintf(message, args);
    va_end(args);
    putchar('\n');
    fflush(stdout);
}

static int python_in_process(void)
{
#ifdef __linux__
    char line[4096];
    int found = 0;
    FILE *maps = fopen("/proc/self/maps", "r");
    if (!maps) return -1;
    while (fgets(line, sizeof line, maps))
        if (strstr(line, "libpython")) found = 1;
    fclose(maps);
    return found;
#else
    return -1;
#endif
}

/* Parse "vr=value,..." (with_values) or "vr,..." into `list`; "-" is the empty list.  0 on a bad list. */
static int parse_list(const char *text, int with_values, List *list)
{
    const char *p = text;
    char *end;
    list->n = 0;
    if (strcmp(text, "-") == 0) return 1;
    while (*p) {
        unsigned long vr;
        if (list->n == MAX_VARIABLES) return 0;
        vr = strtoul(p, &end, 10);
        if (end == p) return 0;
        list->vr[list->n] = (fmi2ValueReference)vr;
        p = end;
        if (with_values) {
            if (*p++ != '=') return 0;
            list->value[list->n] = strtod(p, &end);
            if (end == p) return 0;
            p = end;
        }
        list->n++;
        if (*p == ',') p++;
        else if (*p) return 0;
    }
    return 1;
}

static void *symbol(void *handle, const char *name)
{
    void *p = dlsym(handle, name);
    if (!p) {
        fprintf(stderr, "missing FMI function %s\n", name);
        exit(3);
    }
    return p;
}

#define CHECK(call)                                                                             \
    do {                                                                                        \
        fmi2Status status_ = (call);                                                            \
        if (status_ != fmi2OK) {                                                                \
            fprintf(stderr, "line %d: %s returned %d\n", __LINE__, #call, (int)status_);       \
            free_instance(c);           /* FMI 2.0: an instance in error can be freed */        \
            printf("freed after status %d\n", (int)status_);                                    \
            exit(4);                                                                            \
        }                                                                                       \
    } while (0)

#define LOAD(variable, name) *(void **)(&variable) = symbol(handle, name)

int main(int argc, char **argv)
{
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization;
    fmi2ExitInitializationModeTYPE *exit_initialization;
    fmi2TerminateTYPE *terminate;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2DoStepTYPE *do_step;
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    List parameters, inputs, outputs;
    double dt, u[MAX_VARIABLES], y[MAX_VARIABLES];
    long steps, k, every;
    void *handle;
    fmi2Component c;
    size_t i;

    if (argc != 10) {
        fprintf(stderr, "usage: %s LIBRARY RESOURCES GUID STEPS DT PARAMETERS INPUTS SWITCH OUTPUTS\n", argv[0]);
        return 3;
    }
    steps = strtol(argv[4], NULL, 10);
    dt = strtod(argv[5], NULL);
    every = strtol(argv[8], NULL, 10);
    if (steps < 0 || !(dt > 0) || every < 0 || !parse_list(argv[6], 1, &parameters) ||
        !parse_list(argv[7], 1, &inputs) || !parse_list(argv[9], 0, &outputs)) {
        fprintf(stderr, "bad arguments\n");
        return 3;
    }
    handle = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        fprintf(stderr, "dlopen %s: %s\n", argv[1], dlerror());
        return 3;
    }
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(free_instance, "fmi2FreeInstance");
    LOAD(setup_experiment, "fmi2SetupExperiment");
    LOAD(enter_initialization, "fmi2EnterInitializationMode");
    LOAD(exit_initialization, "fmi2ExitInitializationMode");
    LOAD(terminate, "fmi2Terminate");
    LOAD(set_real, "fmi2SetReal");
    LOAD(get_real, "fmi2GetReal");
    LOAD(do_step, "fmi2DoStep");

    printf("python_in_process %d\n", python_in_process());
    fflush(stdout);
    c = instantiate("python_host", fmi2CoSimulation, argv[3], argv[2], &callbacks, fmi2False, fmi2False);
    printf("python_in_process %d\n", python_in_process());
    for (i = 0; i < 2; i++) {
        const char *name = i == 0 ? "PYTHONHOME" : "PYTHONPATH", *value = getenv(name);
        printf("environment %s %s\n", name, value ? value : "(unset)");
    }
    if (c == NULL) {
        printf("instantiate NULL\n");
        return 2;
    }
    CHECK(setup_experiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    CHECK(enter_initialization(c));
    if (parameters.n > 0) CHECK(set_real(c, parameters.vr, parameters.n, parameters.value));
    CHECK(exit_initialization(c));
    for (k = 0; k < steps; k++) {
        int flip = every > 0 && (k / every) % 2 == 1;
        for (i = 0; i < inputs.n; i++) u[i] = flip ? -inputs.value[i] : inputs.value[i];
        if (inputs.n > 0) CHECK(set_real(c, inputs.vr, inputs.n, u));
        CHECK(do_step(c, k * dt, dt, fmi2True));
        if (outputs.n > 0) CHECK(get_real(c, outputs.vr, outputs.n, y));
        printf("y %ld %.17g", k + 1, (k + 1) * dt);
        for (i = 0; i < outputs.n; i++) printf(" %.17g", y[i]);
        putchar('\n');
    }
    CHECK(terminate(c));
    free_instance(c);
    fflush(stdout);
    return 0;
}
