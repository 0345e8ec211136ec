/*
 * A minimal C importer of the flexsat native plant FMU: no Python anywhere.
 *
 *   host run    LIBRARY GUID STEPS DT ZETA    Co-Simulation run, prints every output of every step
 *   host cycles LIBRARY GUID CYCLES NX        instantiate/use/free cycles (Co-Simulation and Model
 *                                             Exchange with NX states, FMU states, the error paths)
 *   host bench  LIBRARY GUID STEPS DT [IN OUT]
 *                                             time per fmi2DoStep, and per set + doStep + get (the
 *                                             fastest batch of 10000 steps), total time; IN and
 *                                             OUT are the value references of the inputs and outputs,
 *                                             comma-separated ("1,2,3" "4,5,6,7,8,9,10"), as read from
 *                                             the modelDescription.xml (default: the planar FMU's)
 *   host overflow LIBRARY GUID NX             overflowing steps and reads, non-finite arguments: each
 *                                             refused with fmi2Error, the instance left as it was
 *
 * LIBRARY is binaries/<platform>/<modelIdentifier>.so of the extracted FMU, GUID the guid of
 * its modelDescription.xml.  The value references of run, cycles and overflow are the fixed layout
 * of fmu/native.py for the paper's satellite: zeta 0, inputs 1..3 (torque, force, thruster), outputs
 * 4..4+n-1 (n = 7 without stations); bench takes any FMU's (a general satellite's) as arguments.
 *
 * The input of `bench`: input i = 1e-3 (1, 0, 2)[i mod 3] N or N m, the last input's sign flipped at
 * every step of the set + doStep + get loop (the planar FMU: torque 1e-3, force 0, thruster +-2e-3).
 *
 * The input of `run` (held over step k, t_k = k DT):
 *   torque   = 1e-3 N m on [1, 51) s, -1e-3 on [51, 101) s, else 0
 *   force    = 5e-4 N from 30 s on
 *   thruster = 2e-3 sin(2 pi 0.05 t_k) N
 *
 * Exit status 0 when every call returned what it should; the lines printed are
 *   python_in_process 0|1      (Linux: is any libpython mapped into this process?)
 *   y K T Y0 Y1 ... Y6         (run: outputs after step K, at time T)
 *   cycles N errors_logged E   (cycles; every cycle provokes errors on purpose: E = 6 N)
 *   overflow refused R errors_logged E  (overflow: R calls refused as expected, one message each: E = R)
 *   bench ...                  (bench)
 *
 * Compile: cc -std=c99 -O2 -o host host.c -ldl
 */
#define _POSIX_C_SOURCE 200809L

#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

#define N_OUTPUTS 7
#define VR_ZETA 0u
#define VR_TORQUE 1u
#define VR_FORCE 2u
#define VR_THRUSTER 3u
#define VR_OUTPUT0 4u

typedef struct {
    void *handle;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization;
    fmi2ExitInitializationModeTYPE *exit_initialization;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2DoStepTYPE *do_step;
    fmi2GetFMUstateTYPE *get_state;
    fmi2SetFMUstateTYPE *set_state;
    fmi2FreeFMUstateTYPE *free_state;
    fmi2SerializedFMUstateSizeTYPE *serialized_size;
    fmi2SerializeFMUstateTYPE *serialize;
    fmi2DeSerializeFMUstateTYPE *deserialize;
    fmi2EnterContinuousTimeModeTYPE *enter_continuous;
    fmi2GetDerivativesTYPE *get_derivatives;
    fmi2GetContinuousStatesTYPE *get_states;
    fmi2SetContinuousStatesTYPE *set_states;
    fmi2SetTimeTYPE *set_time;
} Api;

static int errors_logged = 0;
static int quiet = 0;

static void logger(fmi2ComponentEnvironment environment, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    va_list args;
    (void)environment;
    if (status == fmi2Error) errors_logged++;
    if (quiet) return;
    va_start(args, message);
    fprintf(stderr, "[%s %s %d] ", instance ? instance : "?", category ? category : "?", (int)status);
    vfprintf(stderr, message, args);
    fputc('\n', stderr);
    va_end(args);
}

static void *symbol(void *handle, const char *name) {
    void *p = dlsym(handle, name);
    if (!p) {
        fprintf(stderr, "missing FMI function %s\n", name);
        exit(3);
    }
    return p;
}

#define LOAD(field, name) *(void **)(&api->field) = symbol(api->handle, name)

static void load(Api *api, const char *library) {
    api->handle = dlopen(library, RTLD_NOW | RTLD_LOCAL);
    if (!api->handle) {
        fprintf(stderr, "dlopen %s: %s\n", library, dlerror());
        exit(3);
    }
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(free_instance, "fmi2FreeInstance");
    LOAD(setup_experiment, "fmi2SetupExperiment");
    LOAD(enter_initialization, "fmi2EnterInitializationMode");
    LOAD(exit_initialization, "fmi2ExitInitializationMode");
    LOAD(terminate, "fmi2Terminate");
    LOAD(reset, "fmi2Reset");
    LOAD(set_real, "fmi2SetReal");
    LOAD(get_real, "fmi2GetReal");
    LOAD(do_step, "fmi2DoStep");
    LOAD(get_state, "fmi2GetFMUstate");
    LOAD(set_state, "fmi2SetFMUstate");
    LOAD(free_state, "fmi2FreeFMUstate");
    LOAD(serialized_size, "fmi2SerializedFMUstateSize");
    LOAD(serialize, "fmi2SerializeFMUstate");
    LOAD(deserialize, "fmi2DeSerializeFMUstate");
    LOAD(enter_continuous, "fmi2EnterContinuousTimeMode");
    LOAD(get_derivatives, "fmi2GetDerivatives");
    LOAD(get_states, "fmi2GetContinuousStates");
    LOAD(set_states, "fmi2SetContinuousStates");
    LOAD(set_time, "fmi2SetTime");
}

static int python_in_process(void) {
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

#define CHECK(call)                                                        \
    do {                                                                   \
        fmi2Status status_ = (call);                                       \
        if (status_ != fmi2OK) {                                           \
            fprintf(stderr, "line %d: %s returned %d\n", __LINE__, #call, (int)status_); \
            exit(4);                                                       \
        }                                                                  \
    } while (0)

#define EXPECT_ERROR(call)                                                 \
    do {                                                                   \
        fmi2Status status_ = (call);                                       \
        if (status_ != fmi2Error) {                                        \
            fprintf(stderr, "line %d: %s returned %d, expected fmi2Error\n", __LINE__, #call, (int)status_); \
            exit(5);                                                       \
        }                                                                  \
    } while (0)

static void inputs_at(double t, double u[3]) {
    u[0] = (t >= 1 && t < 51) ? 1e-3 : ((t >= 51 && t < 101) ? -1e-3 : 0.0);
    u[1] = t >= 30 ? 5e-4 : 0.0;
    u[2] = 2e-3 * sin(2 * 3.141592653589793 * 0.05 * t);
}

static fmi2Component start_cs(Api *api, const char *guid, const fmi2CallbackFunctions *callbacks,
                              const char *name, double zeta, int logging) {
    const fmi2ValueReference vr_zeta = VR_ZETA;
    fmi2Component c = api->instantiate(name, fmi2CoSimulation, guid, "", callbacks, fmi2False,
                                       logging ? fmi2True : fmi2False);
    if (!c) {
        fprintf(stderr, "fmi2Instantiate failed\n");
        exit(4);
    }
    CHECK(api->setup_experiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    CHECK(api->enter_initialization(c));
    CHECK(api->set_real(c, &vr_zeta, 1, &zeta));
    CHECK(api->exit_initialization(c));
    return c;
}

static int run(Api *api, const char *guid, const fmi2CallbackFunctions *callbacks, long steps, double dt,
               double zeta) {
    const fmi2ValueReference vr_in[3] = {VR_TORQUE, VR_FORCE, VR_THRUSTER};
    fmi2ValueReference vr_out[N_OUTPUTS];
    double u[3], y[N_OUTPUTS];
    long k;
    int i;
    fmi2Component c = start_cs(api, guid, callbacks, "host_run", zeta, 0);
    for (i = 0; i < N_OUTPUTS; i++) vr_out[i] = VR_OUTPUT0 + (fmi2ValueReference)i;
    for (k = 0; k < steps; k++) {
        double t = (double)k * dt;
        inputs_at(t, u);
        CHECK(api->set_real(c, vr_in, 3, u));
        CHECK(api->do_step(c, t, dt, fmi2True));
        CHECK(api->get_real(c, vr_out, N_OUTPUTS, y));
        printf("y %ld %.17g", k + 1, (double)(k + 1) * dt);
        for (i = 0; i < N_OUTPUTS; i++) printf(" %.17g", y[i]);
        printf("\n");
    }
    CHECK(api->terminate(c));
    api->free_instance(c);
    return 0;
}

/* One instance's life, with every kind of call the importers make (and some they should not). */
static void cycle(Api *api, const char *guid, const fmi2CallbackFunctions *callbacks, long n, int nx) {
    const fmi2ValueReference vr_in[3] = {VR_TORQUE, VR_FORCE, VR_THRUSTER};
    fmi2ValueReference vr_out[N_OUTPUTS];
    double u[3] = {1e-3, -2e-4, 5e-4}, y[N_OUTPUTS], y_again[N_OUTPUTS], bad = NAN, zeta = 0.02;
    double x[256], dx[256];
    fmi2FMUstate state = NULL, copy = NULL, other = NULL;
    fmi2Byte *buffer;
    size_t size = 0;
    int i;
    char name[64];
    fmi2Component c;
    for (i = 0; i < N_OUTPUTS; i++) vr_out[i] = VR_OUTPUT0 + (fmi2ValueReference)i;
    snprintf(name, sizeof name, "cycle_%ld", n);
    if (n % 2 == 0) {
        c = start_cs(api, guid, callbacks, name, zeta, n % 100 == 0);  /* some with debug logging */
        CHECK(api->set_real(c, vr_in, 3, u));
        CHECK(api->do_step(c, 0.0, 0.1, fmi2True));
        CHECK(api->get_state(c, &state));
        CHECK(api->serialized_size(c, state, &size));
        buffer = (fmi2Byte *)malloc(size);
        CHECK(api->serialize(c, state, buffer, size));
        CHECK(api->deserialize(c, buffer, size, &copy));
        CHECK(api->do_step(c, 0.1, 2.5, fmi2True));
        CHECK(api->get_real(c, vr_out, N_OUTPUTS, y));
        CHECK(api->set_state(c, copy));
        CHECK(api->do_step(c, 0.1, 2.5, fmi2True));
        CHECK(api->get_real(c, vr_out, N_OUTPUTS, y_again));
        if (memcmp(y, y_again, sizeof y) != 0) {
            fprintf(stderr, "cycle %ld: outputs after restoring the FMU state differ\n", n);
            exit(6);
        }
        EXPECT_ERROR(api->set_real(c, vr_in, 1, &bad));            /* NaN input */
        EXPECT_ERROR(api->do_step(c, 2.6, 0.1, fmi2True));          /* in the error state */
        CHECK(api->set_state(c, state));                             /* recover */
        EXPECT_ERROR(api->do_step(c, 0.1, -1.0, fmi2True));          /* negative step */
        CHECK(api->reset(c));
        EXPECT_ERROR(api->do_step(c, 0.0, 0.1, fmi2True));           /* before initialization */
        buffer[0] = 'X';
        EXPECT_ERROR(api->deserialize(c, buffer, size, &other));     /* corrupted */
        EXPECT_ERROR(api->deserialize(c, buffer, size - 1, &other)); /* truncated */
        free(buffer);
        if (other) exit(6);
        CHECK(api->free_state(c, &state));
        CHECK(api->free_state(c, &copy));
        api->free_instance(c);
    } else {
        c = api->instantiate(name, fmi2ModelExchange, guid, "", callbacks, fmi2False, fmi2False);
        if (!c) exit(4);
        CHECK(api->setup_experiment(c, fmi2True, 1e-6, 0.0, fmi2True, 10.0));
        CHECK(api->enter_initialization(c));
        CHECK(api->set_real(c, vr_in, 3, u));
        CHECK(api->exit_initialization(c));
        CHECK(api->enter_continuous(c));
        CHECK(api->set_time(c, 0.5));
        CHECK(api->get_states(c, x, (size_t)nx));
        CHECK(api->get_derivatives(c, dx, (size_t)nx));
        for (i = 0; i < nx; i++) x[i] += 1e-3 * dx[i];
        CHECK(api->set_states(c, x, (size_t)nx));
        CHECK(api->get_state(c, &state));
        EXPECT_ERROR(api->get_states(c, x, (size_t)nx + 1));        /* wrong size */
        EXPECT_ERROR(api->do_step(c, 0.0, 0.1, fmi2True));           /* a Co-Simulation function */
        CHECK(api->set_state(c, state));                             /* recover */
        CHECK(api->get_derivatives(c, dx, (size_t)nx));
        CHECK(api->free_state(c, &state));
        api->free_instance(c);
    }
    /* instantiation failures allocate nothing */
    c = api->instantiate(name, fmi2CoSimulation, "{not-the-guid}", "", callbacks, fmi2False, fmi2False);
    if (c) exit(7);
    c = api->instantiate("", fmi2CoSimulation, guid, "", callbacks, fmi2False, fmi2False);
    if (c) exit(7);
}

static int cycles(Api *api, const char *guid, const fmi2CallbackFunctions *callbacks, long count, int nx) {
    long n;
    if (nx <= 0 || nx > 256) {
        fprintf(stderr, "NX must be in 1 .. 256\n");
        return 2;
    }
    quiet = 1;
    for (n = 0; n < count; n++) cycle(api, guid, callbacks, n, nx);
    printf("cycles %ld errors_logged %d\n", count, errors_logged);
    return 0;
}

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

#define EXPECT_REFUSED(call)                                               \
    do {                                                                   \
        EXPECT_ERROR(call);                                                \
        refused++;                                                         \
    } while (0)

static void same_outputs(Api *api, fmi2Component c, const double expected[N_OUTPUTS], int line) {
    fmi2ValueReference vr_out[N_OUTPUTS];
    double y[N_OUTPUTS];
    int i;
    for (i = 0; i < N_OUTPUTS; i++) vr_out[i] = VR_OUTPUT0 + (fmi2ValueReference)i;
    CHECK(api->get_real(c, vr_out, N_OUTPUTS, y));
    if (memcmp(y, expected, sizeof y) != 0) {
        fprintf(stderr, "line %d: the outputs changed in a refused call\n", line);
        exit(6);
    }
}

/* Steps and reads that would overflow, and non-finite arguments: fmi2Error every time.  An overflow
 * leaves the instance as it was (same outputs, and the next call with a smaller step succeeds and
 * equals the same step in an untouched instance); a non-finite argument puts it in the error state,
 * from which fmi2SetFMUstate recovers. */
static int overflow(Api *api, const char *guid, const fmi2CallbackFunctions *callbacks, int nx) {
    const fmi2ValueReference vr_in[3] = {VR_TORQUE, VR_FORCE, VR_THRUSTER};
    fmi2ValueReference vr_out[N_OUTPUTS];
    double u[3] = {1e-3, -2e-4, 5e-4}, huge_u[3] = {1e300, 0.0, 0.0}, y[N_OUTPUTS], y_reference[N_OUTPUTS];
    double x[256], x_again[256], dx[256];
    fmi2FMUstate state = NULL;
    fmi2Component c, reference, me;
    int i, refused = 0;
    if (nx <= 0 || nx > 256) {
        fprintf(stderr, "NX must be in 1 .. 256\n");
        return 2;
    }
    quiet = 1;
    for (i = 0; i < N_OUTPUTS; i++) vr_out[i] = VR_OUTPUT0 + (fmi2ValueReference)i;
    c = start_cs(api, guid, callbacks, "host_overflow", 1e-3, 0);
    reference = start_cs(api, guid, callbacks, "host_reference", 1e-3, 0);
    CHECK(api->set_real(c, vr_in, 3, u));
    CHECK(api->set_real(reference, vr_in, 3, u));
    CHECK(api->do_step(c, 0.0, 0.1, fmi2True));
    CHECK(api->do_step(reference, 0.0, 0.1, fmi2True));
    CHECK(api->get_real(c, vr_out, N_OUTPUTS, y));
    EXPECT_REFUSED(api->do_step(c, 0.1, 1e200, fmi2True));       /* zero-order-hold factors overflow */
    same_outputs(api, c, y, __LINE__);
    EXPECT_REFUSED(api->do_step(c, 1e308, 1e308, fmi2True));     /* the time overflows */
    same_outputs(api, c, y, __LINE__);
    CHECK(api->set_real(c, vr_in, 3, huge_u));
    EXPECT_REFUSED(api->do_step(c, 0.1, 1e10, fmi2True));        /* finite factors, the states overflow */
    same_outputs(api, c, y, __LINE__);
    CHECK(api->set_real(c, vr_in, 3, u));
    CHECK(api->do_step(c, 0.1, 0.1, fmi2True));                 /* the retry with a smaller step */
    CHECK(api->do_step(reference, 0.1, 0.1, fmi2True));
    CHECK(api->get_real(reference, vr_out, N_OUTPUTS, y_reference));
    same_outputs(api, c, y_reference, __LINE__);
    CHECK(api->get_state(c, &state));
    EXPECT_REFUSED(api->do_step(c, NAN, 0.1, fmi2True));         /* non-finite: the error state */
    EXPECT_REFUSED(api->do_step(c, 0.2, INFINITY, fmi2True));
    CHECK(api->set_state(c, state));                             /* recover */
    CHECK(api->do_step(c, 0.2, 0.1, fmi2True));
    CHECK(api->do_step(reference, 0.2, 0.1, fmi2True));
    CHECK(api->get_real(reference, vr_out, N_OUTPUTS, y_reference));
    same_outputs(api, c, y_reference, __LINE__);
    CHECK(api->free_state(c, &state));
    api->free_instance(c);
    api->free_instance(reference);

    me = api->instantiate("host_overflow_me", fmi2ModelExchange, guid, "", callbacks, fmi2False, fmi2False);
    if (!me) exit(4);
    CHECK(api->setup_experiment(me, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    CHECK(api->enter_initialization(me));
    CHECK(api->set_real(me, vr_in, 3, u));
    CHECK(api->exit_initialization(me));
    CHECK(api->enter_continuous(me));
    for (i = 0; i < nx; i++) x[i] = 1e-4 * (i + 1);
    CHECK(api->set_states(me, x, (size_t)nx));
    CHECK(api->get_state(me, &state));
    EXPECT_REFUSED(api->set_time(me, NAN));                     /* non-finite: the error state */
    CHECK(api->set_state(me, state));
    EXPECT_REFUSED(api->set_time(me, -INFINITY));
    CHECK(api->set_state(me, state));
    x_again[0] = INFINITY;
    for (i = 1; i < nx; i++) x_again[i] = 0.0;
    EXPECT_REFUSED(api->set_states(me, x_again, (size_t)nx));   /* not taken */
    CHECK(api->set_state(me, state));
    CHECK(api->get_states(me, x_again, (size_t)nx));
    if (memcmp(x, x_again, (size_t)nx * sizeof x[0]) != 0) {
        fprintf(stderr, "the states changed in a refused fmi2SetContinuousStates\n");
        exit(6);
    }
    for (i = 0; i < nx; i++) x_again[i] = 1e308;
    CHECK(api->set_states(me, x_again, (size_t)nx));             /* finite: taken ... */
    EXPECT_REFUSED(api->get_derivatives(me, dx, (size_t)nx));   /* ... but -w^2 q overflows */
    CHECK(api->set_states(me, x, (size_t)nx));                   /* no error state: goes on */
    CHECK(api->get_derivatives(me, dx, (size_t)nx));
    CHECK(api->free_state(me, &state));
    api->free_instance(me);
    printf("overflow refused %d errors_logged %d\n", refused, errors_logged);
    return 0;
}

#define MAX_BENCH_VRS 4096
#define BENCH_BATCH 10000L   /* steps per timed batch: the time per step is the fastest batch's */

/* "1,2,3" -> vr[0..n-1]; returns n, or -1 if the text is not a list of at most MAX_BENCH_VRS numbers */
static int parse_vrs(const char *text, fmi2ValueReference *vr) {
    int n = 0;
    char *end;
    if (!text || !*text) return -1;
    for (;;) {
        unsigned long value = strtoul(text, &end, 10);
        if (end == text || n >= MAX_BENCH_VRS) return -1;
        vr[n++] = (fmi2ValueReference)value;
        if (*end == '\0') return n;
        if (*end != ',') return -1;
        text = end + 1;
    }
}

/* STEPS steps in batches of BENCH_BATCH: on a shared machine a batch that another process interrupts only
 * takes longer, so the fastest batch gives the time per step (do_step_ns, round_trip_ns), the sum of them the
 * time of all STEPS (total_round_trip_s: one orbit when STEPS is 864000 at 0.1 s). */
static int bench(Api *api, const char *guid, const fmi2CallbackFunctions *callbacks, long steps, double dt,
                 const char *in_text, const char *out_text) {
    static fmi2ValueReference vr_in[MAX_BENCH_VRS], vr_out[MAX_BENCH_VRS];
    static double u[MAX_BENCH_VRS], y[MAX_BENCH_VRS];
    static const double pattern[3] = {1e-3, 0.0, 2e-3};
    double checksum = 0.0, t0, elapsed, elapsed_round = 0.0, best_step = -1.0, best_round = -1.0, last;
    int n_in, n_out, probe;
    long k, start, end;
    int i;
    fmi2Component c;
    if (in_text) {
        n_in = parse_vrs(in_text, vr_in);
        n_out = parse_vrs(out_text, vr_out);
        if (n_in < 1 || n_out < 1) {
            fprintf(stderr, "bench: IN and OUT must be comma-separated value references (at most %d each)\n",
                    MAX_BENCH_VRS);
            return 2;
        }
    } else {
        n_in = 3;
        n_out = N_OUTPUTS;
        vr_in[0] = VR_TORQUE; vr_in[1] = VR_FORCE; vr_in[2] = VR_THRUSTER;
        for (i = 0; i < n_out; i++) vr_out[i] = VR_OUTPUT0 + (fmi2ValueReference)i;
    }
    for (i = 0; i < n_in; i++) u[i] = pattern[i % 3];
    last = u[n_in - 1] != 0.0 ? u[n_in - 1] : 2e-3;
    probe = n_out > 3 ? 3 : n_out - 1;
    c = start_cs(api, guid, callbacks, "host_bench", 1e-3, 0);
    CHECK(api->set_real(c, vr_in, (size_t)n_in, u));
    CHECK(api->do_step(c, 0.0, dt, fmi2True));       /* fills the step cache */
    for (start = 0; start < steps; start = end) {
        end = start + BENCH_BATCH < steps ? start + BENCH_BATCH : steps;
        t0 = now();
        for (k = start; k < end; k++)
            if (api->do_step(c, (double)k * dt, dt, fmi2True) != fmi2OK) return 4;
        elapsed = (now() - t0) / (double)(end - start);
        if (best_step < 0 || elapsed < best_step) best_step = elapsed;
    }
    CHECK(api->get_real(c, vr_out, (size_t)n_out, y));
    checksum += y[0];
    for (start = 0; start < steps; start = end) {
        end = start + BENCH_BATCH < steps ? start + BENCH_BATCH : steps;
        t0 = now();
        for (k = start; k < end; k++) {
            u[n_in - 1] = (k & 1) ? last : -last;
            if (api->set_real(c, vr_in, (size_t)n_in, u) != fmi2OK) return 4;
            if (api->do_step(c, (double)k * dt, dt, fmi2True) != fmi2OK) return 4;
            if (api->get_real(c, vr_out, (size_t)n_out, y) != fmi2OK) return 4;
            checksum += y[probe];
        }
        elapsed = now() - t0;
        elapsed_round += elapsed;
        elapsed /= (double)(end - start);
        if (best_round < 0 || elapsed < best_round) best_round = elapsed;
    }
    printf("bench steps %ld dt %.17g inputs %d outputs %d do_step_ns %.3f round_trip_ns %.3f "
           "total_round_trip_s %.6f mean_round_trip_ns %.3f checksum %.17g\n",
           steps, dt, n_in, n_out, 1e9 * best_step, 1e9 * best_round, elapsed_round,
           steps > 0 ? 1e9 * elapsed_round / (double)steps : 0.0, checksum);
    CHECK(api->terminate(c));
    api->free_instance(c);
    return 0;
}

int main(int argc, char **argv) {
    Api api;
    fmi2CallbackFunctions callbacks;
    int status = 2;
    memset(&api, 0, sizeof api);
    memset(&callbacks, 0, sizeof callbacks);
    callbacks.logger = logger;
    callbacks.allocateMemory = calloc;
    callbacks.freeMemory = free;
    if (argc < 4) {
        fprintf(stderr, "usage: host run LIB GUID STEPS DT ZETA | cycles LIB GUID N NX "
                "| bench LIB GUID STEPS DT [IN OUT] | overflow LIB GUID NX\n");
        return 2;
    }
    load(&api, argv[2]);
    printf("python_in_process %d\n", python_in_process());
    if (strcmp(argv[1], "run") == 0 && argc == 7)
        status = run(&api, argv[3], &callbacks, atol(argv[4]), atof(argv[5]), atof(argv[6]));
    else if (strcmp(argv[1], "cycles") == 0 && argc == 6)
        status = cycles(&api, argv[3], &callbacks, atol(argv[4]), atoi(argv[5]));
    else if (strcmp(argv[1], "bench") == 0 && (argc == 6 || argc == 8))
        status = bench(&api, argv[3], &callbacks, atol(argv[4]), atof(argv[5]), argc == 8 ? argv[6] : NULL,
                       argc == 8 ? argv[7] : NULL);
    else if (strcmp(argv[1], "overflow") == 0 && argc == 5)
        status = overflow(&api, argv[3], &callbacks, atoi(argv[4]));
    else
        fprintf(stderr, "bad arguments\n");
    dlclose(api.handle);
    return status;
}
