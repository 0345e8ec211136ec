/*
 * A minimal FMI 3.0 importer in C for the native plant FMU (flexsat_native_plant_fmi3.c): it loads the
 * binary with dlopen, with no Python in the process, so that tests/test_native_fmi3.py can run the FMU
 * under valgrind (leaks, invalid accesses) and check its results against python-control.
 *
 *   host_fmi3 run LIB TOKEN STEPS DT VR_INPUT0 N_INPUTS VR_OUTPUT0 N_OUTPUTS
 *       Co-Simulation: STEPS steps of DT with the test's piecewise-constant inputs (torque pulse, force
 *       step, sampled sine on the first three inputs, 0 on the others); prints "y <t> <outputs>" after
 *       each step (%.17g).
 *   host_fmi3 me LIB TOKEN N_STATES
 *       Model Exchange: states x_k = 1e-5 (k + 1), inputs 1e-3; prints "dx <derivatives>", then takes an
 *       FMU state, serializes and deserializes it into a second instance and prints "round_trip <0|1>".
 *   host_fmi3 errors LIB TOKEN VR_N_MODES
 *       Bad requests, each of which must be fmi3Error with one logged message (or a NULL instance):
 *       prints "refused <n> of <m> errors_logged <k>".
 *   host_fmi3 cycles LIB TOKEN N
 *       N instantiate / bad call / free cycles of both interface types.
 * Exit status 0 when every call behaved as stated, 1 otherwise.
 */

#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3FunctionTypes.h"

static int errors_logged = 0;

static void logger(fmi3InstanceEnvironment environment, fmi3Status status, fmi3String category,
                   fmi3String message) {
    (void)environment;
    if (status == fmi3Error) errors_logged++;
    if (getenv("HOST_FMI3_VERBOSE")) fprintf(stderr, "[%d] %s: %s\n", (int)status, category, message);
}

typedef struct {
    void *library;
    fmi3InstantiateModelExchangeTYPE *instantiate_me;
    fmi3InstantiateCoSimulationTYPE *instantiate_cs;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter_initialization;
    fmi3ExitInitializationModeTYPE *exit_initialization;
    fmi3SetFloat64TYPE *set_float64;
    fmi3GetFloat64TYPE *get_float64;
    fmi3SetInt32TYPE *set_int32;
    fmi3DoStepTYPE *do_step;
    fmi3EnterContinuousTimeModeTYPE *enter_continuous;
    fmi3SetContinuousStatesTYPE *set_states;
    fmi3GetContinuousStateDerivativesTYPE *get_derivatives;
    fmi3GetFMUStateTYPE *get_state;
    fmi3SetFMUStateTYPE *set_state;
    fmi3FreeFMUStateTYPE *free_state;
    fmi3SerializedFMUStateSizeTYPE *serialized_size;
    fmi3SerializeFMUStateTYPE *serialize;
    fmi3DeserializeFMUStateTYPE *deserialize;
    fmi3GetContinuousStatesTYPE *get_states;
    fmi3GetClockTYPE *get_clock;
    fmi3EnterConfigurationModeTYPE *enter_configuration;
    fmi3InstantiateScheduledExecutionTYPE *instantiate_se;
    fmi3TerminateTYPE *terminate;
} Api;

static void *symbol(void *library, const char *name, int *missing) {
    void *found = dlsym(library, name);
    if (!found) {
        fprintf(stderr, "missing symbol %s\n", name);
        *missing = 1;
    }
    return found;
}

#define LOAD(field, name) *(void **)(&api->field) = symbol(api->library, name, &missing)

static int load(Api *api, const char *path) {
    int missing = 0;
    api->library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!api->library) {
        fprintf(stderr, "dlopen %s: %s\n", path, dlerror());
        return 0;
    }
    LOAD(instantiate_me, "fmi3InstantiateModelExchange");
    LOAD(instantiate_cs, "fmi3InstantiateCoSimulation");
    LOAD(free_instance, "fmi3FreeInstance");
    LOAD(enter_initialization, "fmi3EnterInitializationMode");
    LOAD(exit_initialization, "fmi3ExitInitializationMode");
    LOAD(set_float64, "fmi3SetFloat64");
    LOAD(get_float64, "fmi3GetFloat64");
    LOAD(set_int32, "fmi3SetInt32");
    LOAD(do_step, "fmi3DoStep");
    LOAD(enter_continuous, "fmi3EnterContinuousTimeMode");
    LOAD(set_states, "fmi3SetContinuousStates");
    LOAD(get_derivatives, "fmi3GetContinuousStateDerivatives");
    LOAD(get_state, "fmi3GetFMUState");
    LOAD(set_state, "fmi3SetFMUState");
    LOAD(free_state, "fmi3FreeFMUState");
    LOAD(serialized_size, "fmi3SerializedFMUStateSize");
    LOAD(serialize, "fmi3SerializeFMUState");
    LOAD(deserialize, "fmi3DeserializeFMUState");
    LOAD(get_states, "fmi3GetContinuousStates");
    LOAD(get_clock, "fmi3GetClock");
    LOAD(enter_configuration, "fmi3EnterConfigurationMode");
    LOAD(instantiate_se, "fmi3InstantiateScheduledExecution");
    LOAD(terminate, "fmi3Terminate");
    if (missing) {
        dlclose(api->library);
        return 0;
    }
    return 1;
}

static fmi3Instance cs(const Api *api, const char *token) {
    return api->instantiate_cs("host", token, NULL, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0, NULL,
                               logger, NULL);
}

static fmi3Instance me(const Api *api, const char *token) {
    return api->instantiate_me("host", token, NULL, fmi3False, fmi3False, NULL, logger);
}

/* the inputs of tests/test_native_fmi3.py host_inputs, held over [t, t + dt) */
static void inputs(double t, double *u, int n) {
    int i;
    for (i = 0; i < n; i++) u[i] = 0.0;
    if (n > 0) u[0] = t >= 1 && t < 51 ? 1e-3 : t >= 51 && t < 101 ? -1e-3 : 0.0;
    if (n > 1) u[1] = t >= 30 ? 5e-4 : 0.0;
    if (n > 2) u[2] = 2e-3 * sin(2 * 3.141592653589793 * 0.05 * t);
}

static int run(const Api *api, const char *token, int steps, double dt, unsigned vr_u0, int nu, unsigned vr_y0,
               int ny) {
    fmi3ValueReference vr_u[64], vr_y[256];
    double u[64], y[256], last = 0.0;
    fmi3Boolean event, terminate, early;
    fmi3Instance instance;
    int k, ok = 1;
    if (nu > 64 || ny > 256) return 0;
    for (k = 0; k < nu; k++) vr_u[k] = vr_u0 + (unsigned)k;
    for (k = 0; k < ny; k++) vr_y[k] = vr_y0 + (unsigned)k;
    instance = cs(api, token);
    if (!instance) return 0;
    ok &= api->enter_initialization(instance, fmi3False, 0.0, 0.0, fmi3False, 0.0) == fmi3OK;
    inputs(0.0, u, nu);
    ok &= api->set_float64(instance, vr_u, (size_t)nu, u, (size_t)nu) == fmi3OK;
    ok &= api->exit_initialization(instance) == fmi3OK;
    for (k = 0; k < steps && ok; k++) {
        double t = k * dt;
        inputs(t, u, nu);
        ok &= api->set_float64(instance, vr_u, (size_t)nu, u, (size_t)nu) == fmi3OK;
        ok &= api->do_step(instance, t, dt, fmi3True, &event, &terminate, &early, &last) == fmi3OK;
        ok &= !event && !terminate && !early;
        ok &= api->get_float64(instance, vr_y, (size_t)ny, y, (size_t)ny) == fmi3OK;
        if (ok) {
            int j;
            printf("y %.17g", last);
            for (j = 0; j < ny; j++) printf(" %.17g", y[j]);
            printf("\n");
        }
    }
    ok &= api->terminate(instance) == fmi3OK;
    api->free_instance(instance);
    return ok;
}

static int model_exchange(const Api *api, const char *token, int nx) {
    fmi3ValueReference vr_u[3] = {1, 2, 3};
    double u[3] = {1e-3, 1e-3, 1e-3};
    double *x = (double *)calloc((size_t)nx, sizeof(double));
    double *dx = (double *)calloc((size_t)nx, sizeof(double));
    double *back = (double *)calloc((size_t)nx, sizeof(double));
    fmi3Instance a = me(api, token), b = me(api, token);
    fmi3FMUState state = NULL, copy = NULL;
    unsigned char *buffer = NULL;
    size_t size = 0;
    int k, ok = x && dx && back && a && b;
    for (k = 0; ok && k < nx; k++) x[k] = 1e-5 * (k + 1);
    if (ok) {
        ok &= api->enter_initialization(a, fmi3False, 0.0, 0.0, fmi3False, 0.0) == fmi3OK;
        ok &= api->set_float64(a, vr_u, 3, u, 3) == fmi3OK;
        ok &= api->exit_initialization(a) == fmi3OK;
        ok &= api->enter_continuous(a) == fmi3OK;
        ok &= api->set_states(a, x, (size_t)nx) == fmi3OK;
        ok &= api->get_derivatives(a, dx, (size_t)nx) == fmi3OK;
    }
    if (ok) {
        printf("dx");
        for (k = 0; k < nx; k++) printf(" %.17g", dx[k]);
        printf("\n");
        /* an FMU state through its serialized form into another instance: the same states */
        ok &= api->get_state(a, &state) == fmi3OK;
        ok &= api->serialized_size(a, state, &size) == fmi3OK;
        buffer = (unsigned char *)malloc(size);
        ok &= buffer != NULL && api->serialize(a, state, buffer, size) == fmi3OK;
        ok &= ok && api->deserialize(b, buffer, size, &copy) == fmi3OK;
        ok &= ok && api->set_state(b, copy) == fmi3OK;
        ok &= ok && api->get_states(b, back, (size_t)nx) == fmi3OK;
        ok &= ok && memcmp(back, x, (size_t)nx * sizeof(double)) == 0;
        printf("round_trip %d\n", ok);
        if (state) api->free_state(a, &state);
        if (copy) api->free_state(b, &copy);
    }
    free(buffer);
    free(x);
    free(dx);
    free(back);
    if (a) api->free_instance(a);
    if (b) api->free_instance(b);
    return ok;
}

/* each request must be refused: fmi3Error (or a NULL instance) with one more logged message */
static int refused(int before, int refused_call, int *count) {
    int ok = refused_call && errors_logged == before + 1;
    *count += ok;
    return ok;
}

static int errors(const Api *api, const char *token, unsigned vr_n_modes) {
    fmi3ValueReference zeta = 0, n_modes = vr_n_modes, nowhere = 999999u;
    double bad_zeta = 1.5, value = 0.0, last = 0.0;
    fmi3Int32 bad_modes = 99;
    fmi3Boolean flag;
    fmi3Clock clock = fmi3False;
    int count = 0, total = 0, before;
    fmi3Instance instance;

#define REFUSE(call) (before = errors_logged, total++, refused(before, (call), &count))
    REFUSE(cs(api, "{not-this-token}") == NULL);
    REFUSE(api->instantiate_cs("host", token, NULL, fmi3False, fmi3False, fmi3True, fmi3False, NULL, 0, NULL,
                               logger, NULL) == NULL);
    REFUSE(api->instantiate_se("host", token, NULL, fmi3False, fmi3False, NULL, logger, NULL, NULL, NULL) == NULL);
    instance = cs(api, token);
    if (!instance) return 0;
    REFUSE(api->set_float64(instance, &zeta, 1, &bad_zeta, 1) == fmi3Error);
    api->free_instance(instance);
    instance = cs(api, token);
    if (!instance) return 0;
    REFUSE(api->set_int32(instance, &n_modes, 1, &bad_modes, 1) == fmi3Error);
    api->free_instance(instance);
    instance = cs(api, token);
    if (!instance) return 0;
    REFUSE(api->get_float64(instance, &nowhere, 1, &value, 1) == fmi3Error);      /* not yet readable */
    api->free_instance(instance);
    instance = cs(api, token);
    if (!instance) return 0;
    REFUSE(api->set_float64(instance, &nowhere, 1, &value, 1) == fmi3Error);
    api->free_instance(instance);
    instance = cs(api, token);
    if (!instance) return 0;
    REFUSE(api->set_float64(instance, &zeta, 1, &bad_zeta, 2) == fmi3Error);     /* nValues != nvr */
    api->free_instance(instance);
    instance = cs(api, token);
    if (!instance) return 0;
    REFUSE(api->do_step(instance, 0.0, 0.1, fmi3True, &flag, &flag, &flag, &last) == fmi3Error);  /* sequence */
    api->free_instance(instance);
    instance = cs(api, token);
    if (!instance) return 0;
    api->enter_initialization(instance, fmi3False, 0.0, 0.0, fmi3False, 0.0);
    api->exit_initialization(instance);
    REFUSE(api->do_step(instance, 0.0, 0.1, fmi3True, NULL, &flag, &flag, &last) == fmi3Error);   /* NULL */
    api->free_instance(instance);
    instance = cs(api, token);
    if (!instance) return 0;
    api->enter_initialization(instance, fmi3False, 0.0, 0.0, fmi3False, 0.0);
    api->exit_initialization(instance);
    REFUSE(api->do_step(instance, 0.0, 1e200, fmi3True, &flag, &flag, &flag, &last) == fmi3Error);  /* overflow */
    REFUSE(api->get_clock(instance, &zeta, 1, &clock) == fmi3Error);
    REFUSE(api->enter_configuration(instance) == fmi3Error);
    api->free_instance(instance);
    instance = me(api, token);
    if (!instance) return 0;
    REFUSE(api->do_step(instance, 0.0, 0.1, fmi3True, &flag, &flag, &flag, &last) == fmi3Error);  /* ME */
    api->free_instance(instance);
    /* a NULL instance: nothing to log with, refused without a message */
    before = errors_logged;
    total++;
    if (api->set_float64(NULL, &zeta, 1, &bad_zeta, 1) == fmi3Error && errors_logged == before) count++;
#undef REFUSE
    printf("refused %d of %d errors_logged %d\n", count, total, errors_logged);
    return count == total;
}

static int cycles(const Api *api, const char *token, int n) {
    fmi3ValueReference zeta = 0;
    double bad_zeta = -1.0;
    int k, ok = 1;
    for (k = 0; k < n && ok; k++) {
        fmi3Instance a = cs(api, token), b = me(api, token);
        ok = a && b;
        if (ok) ok &= api->set_float64(a, &zeta, 1, &bad_zeta, 1) == fmi3Error;
        if (ok) ok &= api->set_float64(b, &zeta, 1, &bad_zeta, 1) == fmi3Error;
        if (a) api->free_instance(a);
        if (b) api->free_instance(b);
    }
    printf("cycles %d errors_logged %d\n", k, errors_logged);
    return ok;
}

int main(int argc, char **argv) {
    Api api;
    int ok;
    if (argc < 4) {
        fprintf(stderr, "usage: %s run|me|errors|cycles LIB TOKEN ...\n", argv[0]);
        return 2;
    }
    memset(&api, 0, sizeof api);
    if (!load(&api, argv[2])) return 1;
    if (!strcmp(argv[1], "run") && argc == 10)
        ok = run(&api, argv[3], atoi(argv[4]), atof(argv[5]), (unsigned)atoi(argv[6]), atoi(argv[7]),
                 (unsigned)atoi(argv[8]), atoi(argv[9]));
    else if (!strcmp(argv[1], "me") && argc == 5)
        ok = model_exchange(&api, argv[3], atoi(argv[4]));
    else if (!strcmp(argv[1], "errors") && argc == 5)
        ok = errors(&api, argv[3], (unsigned)atoi(argv[4]));
    else if (!strcmp(argv[1], "cycles") && argc == 5)
        ok = cycles(&api, argv[3], atoi(argv[4]));
    else {
        fprintf(stderr, "bad arguments for %s\n", argv[1]);
        ok = 0;
    }
    dlclose(api.library);
    return ok ? 0 : 1;
}
