/*
 * A C host of the closed loop of the three native flexsat FMUs: no Python anywhere.
 *
 *   host_loop PLANT_LIB PLANT_GUID CONTROLLER_LIB CONTROLLER_GUID THRUSTER_LIB THRUSTER_GUID STEPS DT
 *             [ROLE:TYPE:VR=VALUE ...]
 *
 * LIB is binaries/<platform>/<modelIdentifier>.so of each extracted FMU (flexsat_native_plant,
 * flexsat_native_controller, flexsat_native_thruster: python -m fmu build --native), GUID the guid of its
 * modelDescription.xml.  Each ROLE:TYPE:VR=VALUE (ROLE plant, controller or thruster; TYPE r for Real, i
 * for Integer) is set after fmi2EnterInitializationMode, in the order given: parameters and start
 * values of inputs (e.g. controller:r:8=0.005, the attitude reference of a slew).
 *
 * The loop is that of fmu.master.cosimulate for an actuated LoopSpec (_run_actuated), Gauss-Seidel:
 * instances thruster, plant, controller (instantiated in that order, fmi2SetupExperiment at t0 = 0), then
 * for k = 0 .. STEPS-1 at t_k = k DT:
 *
 *   thruster.thruster (the disturbance at t_k) out; plant outputs y_k out;
 *   controller.attitude = plant.attitude; controller.torque (the torque command, feed-through) out;
 *   thruster.torque_command = controller.torque; thruster.torque and thruster.firing out (feed-through);
 *   plant.torque = thruster.torque, plant.thruster = thruster.thruster (plant.force stays 0);
 *   print the row; fmi2DoStep(t_k, DT) on thruster, plant, controller.
 *
 * The value references are the fixed layouts of fmu/native.py (the paper's satellite without stations:
 * plant inputs torque 1, force 2, thruster 3, outputs 4 .. 10) and fmu/native_loop.py (controller:
 * attitude 7, attitude_reference 8, torque 9; thruster: thruster 3, torque_command 12, torque 13,
 * firing 14, an Integer); tests/test_native_loop.py checks them against the model descriptions.
 *
 * Output (stdout): the line "# python_in_process 0|1" (Linux: is any libpython mapped into this process?),
 * the CSV header
 *   time,attitude,rate,translation,tip_deflection_1,tip_deflection_2,root_moment_1,root_moment_2,
 *   torque_command,torque,firing,thruster
 * (fmu.master.ACTUATED_SIGNALS), then one row per step, every Real with %.17g (it reads back exactly).
 * FMU log messages go to stderr.  Exit status 0 when every call returned fmi2OK, 1 when a call failed
 * (the function and the status on stderr), 2 for a bad command line, 3 when a library or function is
 * missing.
 *
 * Compile: cc -std=c99 -O2 -I<the sources folder of a native FMU> -o host_loop host_loop.c -ldl
 */
#define _POSIX_C_SOURCE 200809L

#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define N_PLANT_OUTPUTS 7
#define VR_PLANT_TORQUE 1u
#define VR_PLANT_THRUSTER 3u
#define VR_PLANT_OUTPUT0 4u
#define VR_CONTROLLER_ATTITUDE 7u
#define VR_CONTROLLER_TORQUE 9u
#define VR_THRUSTER_THRUSTER 3u
#define VR_THRUSTER_TORQUE_COMMAND 12u
#define VR_THRUSTER_TORQUE 13u
#define VR_THRUSTER_FIRING 14u

enum { PLANT, CONTROLLER, THRUSTER, N_ROLES };
static const char *const role_names[N_ROLES] = {"plant", "controller", "thruster"};

typedef struct {
    void *handle;
    fmi2Component component;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization;
    fmi2ExitInitializationModeTYPE *exit_initialization;
    fmi2TerminateTYPE *terminate;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2GetIntegerTYPE *get_integer;
    fmi2DoStepTYPE *do_step;
} Fmu;

/* the FMI logger's signature: (environment, instance, status, category, message, ...) */
static void log_message(fmi2ComponentEnvironment environment, fmi2String instance, fmi2Status status,
                        fmi2String category, fmi2String message, ...) {
    va_list args;
    (void)environment;
    va_start(args, message);
    fprintf(stderr, "[%s %s %d] ", instance ? instance : "?", category ? category : "?", (int)status);
    vfprintf(stderr, message, args);
    fputc('\n', stderr);
    va_end(args);
}

static void *symbol(void *handle, const char *library, const char *name) {
    void *p = dlsym(handle, name);
    if (!p) {
        fprintf(stderr, "%s: missing FMI function %s\n", library, name);
        exit(3);
    }
    return p;
}

#define LOAD(field, name) *(void **)(&fmu->field) = symbol(fmu->handle, library, name)

static void load(Fmu *fmu, const char *library) {
    fmu->handle = dlopen(library, RTLD_NOW | RTLD_LOCAL);
    if (!fmu->handle) {
        fprintf(stderr, "dlopen %s: %s\n", library, dlerror());
        exit(3);
    }
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(free_instance, "fmi2FreeInstance");
    LOAD(setup_experiment, "fmi2SetupExperiment");
    LOAD(enter_initialization, "fmi2EnterInitializationMode");
    LOAD(exit_initialization, "fmi2ExitInitializationMode");
    LOAD(terminate, "fmi2Terminate");
    LOAD(set_real, "fmi2SetReal");
    LOAD(get_real, "fmi2GetReal");
    LOAD(set_integer, "fmi2SetInteger");
    LOAD(get_integer, "fmi2GetInteger");
    LOAD(do_step, "fmi2DoStep");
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

#define CHECK(call, what)                                                                  \
    do {                                                                                   \
        fmi2Status status_ = (call);                                                       \
        if (status_ != fmi2OK) {                                                           \
            fprintf(stderr, "%s returned status %d\n", what, (int)status_);                 \
            failed = 1;                                                                    \
            goto done;                                                                     \
        }                                                                                  \
    } while (0)

/* ROLE:TYPE:VR=VALUE -> role, type ('r' or 'i'), vr, value; 0 if it does not parse. */
static int parse_setting(const char *text, int *role, char *type, fmi2ValueReference *vr, double *value) {
    char name[16];
    char kind;
    unsigned long reference;
    char *end;
    const char *colon = strchr(text, ':');
    int k;
    if (!colon || colon - text >= (long)sizeof name) return 0;
    memcpy(name, text, (size_t)(colon - text));
    name[colon - text] = '\0';
    *role = -1;
    for (k = 0; k < N_ROLES; k++)
        if (strcmp(name, role_names[k]) == 0) *role = k;
    if (*role < 0) return 0;
    kind = colon[1];
    if ((kind != 'r' && kind != 'i') || colon[2] != ':') return 0;
    reference = strtoul(colon + 3, &end, 10);
    if (end == colon + 3 || *end != '=') return 0;
    *vr = (fmi2ValueReference)reference;
    *type = kind;
    *value = strtod(end + 1, &end);
    return *end == '\0';
}

int main(int argc, char **argv) {
    Fmu fmus[N_ROLES];
    const fmi2CallbackFunctions callbacks = {log_message, calloc, free, NULL, NULL};
    const int order[N_ROLES] = {THRUSTER, PLANT, CONTROLLER};     /* instantiated and stepped in this order */
    const fmi2ValueReference plant_in[2] = {VR_PLANT_TORQUE, VR_PLANT_THRUSTER};
    const fmi2ValueReference controller_attitude = VR_CONTROLLER_ATTITUDE, controller_torque = VR_CONTROLLER_TORQUE;
    const fmi2ValueReference thrust_out = VR_THRUSTER_THRUSTER, command_in = VR_THRUSTER_TORQUE_COMMAND;
    const fmi2ValueReference actuator_out = VR_THRUSTER_TORQUE, firing_out = VR_THRUSTER_FIRING;
    fmi2ValueReference plant_out[N_PLANT_OUTPUTS];
    double y[N_PLANT_OUTPUTS], u[2], command, actuator, thrust, dt, t;
    fmi2Integer firing;
    long steps, k;
    int failed = 0, j, n;
    if (argc < 9) {
        fprintf(stderr, "usage: host_loop PLANT_LIB PLANT_GUID CONTROLLER_LIB CONTROLLER_GUID THRUSTER_LIB "
                        "THRUSTER_GUID STEPS DT [ROLE:TYPE:VR=VALUE ...]\n");
        return 2;
    }
    steps = atol(argv[7]);
    dt = atof(argv[8]);
    if (steps < 1 || !(dt > 0)) {
        fprintf(stderr, "STEPS must be >= 1 and DT > 0, got %s %s\n", argv[7], argv[8]);
        return 2;
    }
    for (j = 0; j < N_PLANT_OUTPUTS; j++) plant_out[j] = VR_PLANT_OUTPUT0 + (fmi2ValueReference)j;
    memset(fmus, 0, sizeof fmus);
    for (j = 0; j < N_ROLES; j++) load(&fmus[j], argv[1 + 2 * j]);
    printf("# python_in_process %d\n", python_in_process());

    for (n = 0; n < N_ROLES; n++) {
        Fmu *f = &fmus[order[n]];
        f->component = f->instantiate(role_names[order[n]], fmi2CoSimulation, argv[2 + 2 * order[n]], "", &callbacks,
                                      fmi2False, fmi2False);
        if (!f->component) {
            fprintf(stderr, "fmi2Instantiate of the %s failed\n", role_names[order[n]]);
            failed = 1;
            goto done;
        }
        CHECK(f->setup_experiment(f->component, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment");
        CHECK(f->enter_initialization(f->component), "fmi2EnterInitializationMode");
    }
    for (j = 9; j < argc; j++) {
        int role;
        char type;
        fmi2ValueReference vr;
        double value;
        if (!parse_setting(argv[j], &role, &type, &vr, &value)) {
            fprintf(stderr, "bad setting %s: expected ROLE:TYPE:VR=VALUE (ROLE plant, controller or thruster, "
                            "TYPE r or i)\n", argv[j]);
            failed = 2;
            goto done;
        }
        if (type == 'r') {
            CHECK(fmus[role].set_real(fmus[role].component, &vr, 1, &value), argv[j]);
        } else {
            const fmi2Integer integer = (fmi2Integer)value;
            CHECK(fmus[role].set_integer(fmus[role].component, &vr, 1, &integer), argv[j]);
        }
    }
    for (n = 0; n < N_ROLES; n++)
        CHECK(fmus[order[n]].exit_initialization(fmus[order[n]].component), "fmi2ExitInitializationMode");

    printf("time,attitude,rate,translation,tip_deflection_1,tip_deflection_2,root_moment_1,root_moment_2,"
           "torque_command,torque,firing,thruster\n");
    for (k = 0; k < steps; k++) {
        Fmu *p = &fmus[PLANT], *c = &fmus[CONTROLLER], *h = &fmus[THRUSTER];
        t = 0.0 + (double)k * dt;
        CHECK(h->get_real(h->component, &thrust_out, 1, &thrust), "thruster fmi2GetReal(thruster)");
        CHECK(p->get_real(p->component, plant_out, N_PLANT_OUTPUTS, y), "plant fmi2GetReal(outputs)");
        CHECK(c->set_real(c->component, &controller_attitude, 1, &y[0]), "controller fmi2SetReal(attitude)");
        CHECK(c->get_real(c->component, &controller_torque, 1, &command), "controller fmi2GetReal(torque)");
        CHECK(h->set_real(h->component, &command_in, 1, &command), "thruster fmi2SetReal(torque_command)");
        CHECK(h->get_real(h->component, &actuator_out, 1, &actuator), "thruster fmi2GetReal(torque)");
        CHECK(h->get_integer(h->component, &firing_out, 1, &firing), "thruster fmi2GetInteger(firing)");
        u[0] = actuator;
        u[1] = thrust;
        CHECK(p->set_real(p->component, plant_in, 2, u), "plant fmi2SetReal(torque, thruster)");
        printf("%.17g", t);
        for (j = 0; j < N_PLANT_OUTPUTS; j++) printf(",%.17g", y[j]);
        printf(",%.17g,%.17g,%d,%.17g\n", command, actuator, (int)firing, thrust);
        for (n = 0; n < N_ROLES; n++)
            CHECK(fmus[order[n]].do_step(fmus[order[n]].component, t, dt, fmi2True), "fmi2DoStep");
    }
    for (n = 0; n < N_ROLES; n++)
        CHECK(fmus[order[n]].terminate(fmus[order[n]].component), "fmi2Terminate");

done:
    for (j = 0; j < N_ROLES; j++) {
        if (fmus[j].component) fmus[j].free_instance(fmus[j].component);
        if (fmus[j].handle) dlclose(fmus[j].handle);
    }
    fflush(stdout);
    return failed;
}
