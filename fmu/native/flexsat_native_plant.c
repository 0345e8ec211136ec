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
 * file is the same for every FMU.  Plain C99 (stdlib, string, math, float, stdio,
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
 * Build a binary FMU without a function prefix:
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

#define NB FLEXSAT_N_BLOCKS
#define NX FLEXSAT_N_STATES
#define NU FLEXSAT_N_INPUTS
#define NY FLEXSAT_N_OUTPUTS
#define NC FLEXSAT_N_REAL_CONSTANTS
/* NB and NY rounded up to a multiple of 4: the per-step loops run over whole vectors (zero padding) */
#define NBP ((NB + 3) / 4 * 4)
#define TEXT_(x) #x
#define TEXT(x) TEXT_(x)         /* a macro's value as a string literal */
#define NYP ((NY + 3) / 4 * 4)

#define INSTANCE_MAGIC 0x464c5853u  /* "FLXS" */
#define STATE_MAGIC 0x464c5854u     /* "FLXT" */
#define FREED_MAGIC 0xdeadf1e5u
#define MESSAGE_SIZE 640

#define SERIAL_MAGIC "FLXNATS"      /* 8 bytes with its NUL */
#define SERIAL_VERSION 2u          /* 2: n_modes in the header */
#define SERIAL_BYTE_ORDER 0x01020304u
#define SERIAL_GUID_SIZE 48
#define SERIAL_HEADER_SIZE (8 + 7 * 4 + SERIAL_GUID_SIZE)
#define SERIAL_SIZE (SERIAL_HEADER_SIZE + 8 * (2 + NU + NX))

/* -- modes of the FMI 2.0 state machine ------------------------------------ */
enum {
    MODE_INSTANTIATED = 1 << 0,
    MODE_INITIALIZATION = 1 << 1,
    MODE_EVENT = 1 << 2,          /* Model Exchange */
    MODE_CONTINUOUS = 1 << 3,     /* Model Exchange */
    MODE_STEP_COMPLETE = 1 << 4,  /* Co-Simulation */
    MODE_TERMINATED = 1 << 5,
    MODE_ERROR = 1 << 6
};
#define MODE_ANY (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS \
                  | MODE_STEP_COMPLETE | MODE_TERMINATED | MODE_ERROR)
/* Model Exchange: where states, derivatives and event indicators can be read */
#define MODE_ME_READABLE (MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS | MODE_TERMINATED | MODE_ERROR)
#define MODE_READABLE (MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS | MODE_STEP_COMPLETE \
                       | MODE_TERMINATED | MODE_ERROR)

/* what an FMU state holds: everything that evolves */
typedef struct {
    int mode;
    int n_modes;            /* flexible modes kept, 0 .. FLEXSAT_N_FLEXIBLE (fixed parameter) */
    double time;
    double zeta;
    double u[NU];
    double x[NX];           /* q_0, dq_0, q_1, dq_1, ... */
} Dynamic;

typedef struct {
    unsigned magic;
    fmi2Type type;
    Dynamic d;
} SavedState;

typedef struct {
    unsigned magic;
    fmi2Type type;
    char *name;
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocate;
    fmi2CallbackFreeMemory release;
    fmi2ComponentEnvironment environment;
    int logging_on;
    int log_errors;          /* category logStatusError (on unless turned off) */
    int log_calls;           /* category logCalls */
    int log_warnings;        /* category logStatusWarning (on unless turned off) */
    int log_discards;        /* category logStatusDiscard (shown in debug mode only, FMI 2.0 2.1.3) */
    Dynamic d;
    int layout_n_modes;      /* the n_modes the output gains and the step's factors below are laid out for */
    /* exact zero-order hold of the last step size and zeta, laid out for loops over the blocks j
     * (contiguous in j, zero past NB): the step is a few vector loops */
    int cache_valid;
    double cache_h;
    double cache_zeta;
    double phi11[NBP], phi12[NBP], phi21[NBP], phi22[NBP];
    double gamma_b_q[NU][NBP];   /* Gamma_1 b_j: [i][j] = Gamma_1 of block j times b_ji */
    double gamma_b_v[NU][NBP];   /* Gamma_2 b_j */
    double q_next[NBP], v_next[NBP];  /* the states after a step, taken only if all are finite */
    double x_next[NX];       /* interleaved, for the message naming a state that is not finite */
    /* the output gains C, transposed: [j][k] = C[k][2j] (positions), C[k][2j + 1] (velocities), zero
     * past NY; every output at once is then a loop over the blocks of vector updates over the outputs */
    double c_position_t[NB][NYP];
    double c_velocity_t[NB][NYP];
    int velocity_gains[NYP / 4];  /* is any velocity gain of outputs 4 c .. 4 c + 3 not zero? */
    double y[NYP];           /* every output, computed by fmi2GetReal when it reads several */
} Instance;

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

/* Log an error and return fmi2Error, leaving the instance as it was (no error state): a call refused
 * because its result would overflow, which the importer can retry differently. */
static fmi2Status refuse(Instance *s, const char *format, ...) {
    va_list args;
    if (s->log_errors) {
        va_start(args, format);
        emit(s->logger, s->environment, s->name, fmi2Error, "logStatusError", format, args);
        va_end(args);
    }
    return fmi2Error;
}

/* Log a warning (category logStatusWarning) and return fmi2Warning: the call did its work. */
static fmi2Status warn(Instance *s, const char *format, ...) {
    va_list args;
    if (s->log_warnings) {
        va_start(args, format);
        emit(s->logger, s->environment, s->name, fmi2Warning, "logStatusWarning", format, args);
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
        emit(s->logger, s->environment, s->name, fmi2Discard, "logStatusDiscard", format, args);
        va_end(args);
    }
    return fmi2Discard;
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
    case MODE_EVENT: return "event mode";
    case MODE_CONTINUOUS: return "continuous-time mode";
    case MODE_STEP_COMPLETE: return "step complete";
    case MODE_TERMINATED: return "terminated";
    case MODE_ERROR: return "error state (after an earlier fmi2Error: only fmi2Get*, FMU states, "
                            "fmi2Reset and fmi2FreeInstance are allowed)";
    default: return "unknown";
    }
}

/* The instance behind `c`, or NULL (a NULL or foreign pointer: nothing can be logged). */
static Instance *instance_of(fmi2Component c) {
    Instance *s = (Instance *)c;
    if (!s || s->magic != INSTANCE_MAGIC) return NULL;
    return s;
}

/* Check the calling sequence; on failure log, enter the error state and return 0. */
static int allowed(Instance *s, const char *function, int modes) {
    if (s->d.mode & modes) return 1;
    fail(s, "%s: not allowed in %s (illegal call sequence)", function, mode_name(s->d.mode));
    return 0;
}

static int require_type(Instance *s, const char *function, fmi2Type type) {
    if (s->type == type) return 1;
    fail(s, "%s is a %s function; this instance was instantiated for %s", function,
         type == fmi2ModelExchange ? "Model Exchange" : "Co-Simulation",
         s->type == fmi2ModelExchange ? "Model Exchange" : "Co-Simulation");
    return 0;
}

#define GET_INSTANCE(function, modes)                      \
    Instance *s = instance_of(c);                          \
    if (!s) return fmi2Error;                              \
    log_call(s, "%s", function);                           \
    if (!allowed(s, function, modes)) return fmi2Error;

/* a Model Exchange (fmi2ModelExchange) or Co-Simulation (fmi2CoSimulation) function */
#define GET_TYPED_INSTANCE(function, type, modes)                                    \
    Instance *s = instance_of(c);                                                    \
    if (!s) return fmi2Error;                                                        \
    log_call(s, "%s", function);                                                     \
    if (!require_type(s, function, type) || !allowed(s, function, modes)) return fmi2Error;

#define NOT_NULL(pointer, function, what)                                          \
    if (!(pointer)) return fail(s, "%s: %s must not be NULL", function, what);

/* -- the model ------------------------------------------------------------------- */

/* The blocks kept: the rigid-body blocks and the first n_modes flexible ones (j < kept); the others are
 * dropped: no input reaches them, no output reads them, their states are held at 0. */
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

static double output(const Instance *s, int k) {
    double y = 0.0;
    int j, kept = kept_blocks(&s->d);
    for (j = 0; j < kept; j++)
        y += flexsat_c_position[k][j] * s->d.x[2 * j] + flexsat_c_velocity[k][j] * s->d.x[2 * j + 1];
    return y;
}

/* Every output into s->y, with for each output k the same sums as output(s, k): y_k = 0, then
 * y_k += C[k][2j] q_j + C[k][2j + 1] dq_j for j = 0, 1, ... in that order, so the same values to the bit
 * (a block dropped by n_modes has zero gains here and zero states: its terms are +0, which change no sum).
 * Eight outputs at a time (the transposed gains, contiguous in k), in independent accumulators; for a
 * group of outputs whose velocity gains are all zero (usually all but the rates) the term is C[k][2j] q_j
 * alone: dropping the product 0 dq_j (+-0, the states are finite) changes no sum, since (rounding to
 * nearest) a sum that starts at +0 is never -0 and adding +-0 to anything else leaves it unchanged. */
#define OUTPUT_TERM(n) (cq[n] * q + cv[n] * v)
#define POSITION_TERM(n) (cq[n] * q)
static void all_outputs(Instance *s) {
    int c = 0, j;
    for (; c + 8 <= NYP; c += 8) {
        double y0 = 0.0, y1 = 0.0, y2 = 0.0, y3 = 0.0, y4 = 0.0, y5 = 0.0, y6 = 0.0, y7 = 0.0;
        if (s->velocity_gains[c / 4] || s->velocity_gains[c / 4 + 1]) {
            for (j = 0; j < NB; j++) {
                const double q = s->d.x[2 * j], v = s->d.x[2 * j + 1];
                const double *cq = s->c_position_t[j] + c, *cv = s->c_velocity_t[j] + c;
                y0 += OUTPUT_TERM(0); y1 += OUTPUT_TERM(1); y2 += OUTPUT_TERM(2); y3 += OUTPUT_TERM(3);
                y4 += OUTPUT_TERM(4); y5 += OUTPUT_TERM(5); y6 += OUTPUT_TERM(6); y7 += OUTPUT_TERM(7);
            }
        } else {
            for (j = 0; j < NB; j++) {
                const double q = s->d.x[2 * j];
                const double *cq = s->c_position_t[j] + c;
                y0 += POSITION_TERM(0); y1 += POSITION_TERM(1); y2 += POSITION_TERM(2); y3 += POSITION_TERM(3);
                y4 += POSITION_TERM(4); y5 += POSITION_TERM(5); y6 += POSITION_TERM(6); y7 += POSITION_TERM(7);
            }
        }
        s->y[c] = y0; s->y[c + 1] = y1; s->y[c + 2] = y2; s->y[c + 3] = y3;
        s->y[c + 4] = y4; s->y[c + 5] = y5; s->y[c + 6] = y6; s->y[c + 7] = y7;
    }
    if (c < NYP) {           /* the last four (NYP is a multiple of 4) */
        double y0 = 0.0, y1 = 0.0, y2 = 0.0, y3 = 0.0;
        if (s->velocity_gains[c / 4]) {
            for (j = 0; j < NB; j++) {
                const double q = s->d.x[2 * j], v = s->d.x[2 * j + 1];
                const double *cq = s->c_position_t[j] + c, *cv = s->c_velocity_t[j] + c;
                y0 += OUTPUT_TERM(0); y1 += OUTPUT_TERM(1); y2 += OUTPUT_TERM(2); y3 += OUTPUT_TERM(3);
            }
        } else {
            for (j = 0; j < NB; j++) {
                const double q = s->d.x[2 * j];
                const double *cq = s->c_position_t[j] + c;
                y0 += POSITION_TERM(0); y1 += POSITION_TERM(1); y2 += POSITION_TERM(2); y3 += POSITION_TERM(3);
            }
        }
        s->y[c] = y0; s->y[c + 1] = y1; s->y[c + 2] = y2; s->y[c + 3] = y3;
    }
}
#undef OUTPUT_TERM
#undef POSITION_TERM

/* The transposed output gains of the kept blocks (zero for the blocks n_modes drops and past NY) and the
 * zero padding of the step's factors; invalidates the step's factors (compute_zoh zeroes the dropped
 * blocks').  At instantiation and whenever n_modes changes (the importer's allocateMemory zeroes, but
 * this does not rely on it). */
static void set_layout(Instance *s) {
    int i, j, k, kept = kept_blocks(&s->d);
    for (i = 0; i < NU; i++)
        for (j = NB; j < NBP; j++) s->gamma_b_q[i][j] = s->gamma_b_v[i][j] = 0.0;
    for (j = NB; j < NBP; j++) s->phi11[j] = s->phi12[j] = s->phi21[j] = s->phi22[j] = 0.0;
    for (k = 0; k < NYP / 4; k++) s->velocity_gains[k] = 0;
    for (j = 0; j < NB; j++)
        for (k = 0; k < NYP; k++) {
            s->c_position_t[j][k] = k < NY && j < kept ? flexsat_c_position[k][j] : 0.0;
            s->c_velocity_t[j][k] = k < NY && j < kept ? flexsat_c_velocity[k][j] : 0.0;
            if (s->c_velocity_t[j][k] != 0.0) s->velocity_gains[k / 4] = 1;
        }
    s->layout_n_modes = s->d.n_modes;
    s->cache_valid = 0;
}

/* After s->d.n_modes may have changed (fmi2SetInteger, fmi2SetFMUstate, fmi2Reset): the layout for it. */
static void use_n_modes(Instance *s) {
    if (s->layout_n_modes != s->d.n_modes) set_layout(s);
}

static double generalized_force(const Instance *s, int j) {
    double f = 0.0;
    int i;
    for (i = 0; i < NU; i++) f += flexsat_b[j][i] * s->d.u[i];
    return f;
}

/* der(x)[k]; 0 for a block dropped by n_modes (its states are held at 0) */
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

/* The exact zero-order hold of every block for step h (statespace.discretization.zoh_blocks); a block
 * dropped by n_modes gets zero factors (its states, held at 0, stay +0).
 * Returns -1, or the first block whose factors are not finite (overflow: the cache is then invalid). */
static int compute_zoh(Instance *s, double h) {
    int j, i, finite, kept = kept_blocks(&s->d);
    for (j = 0; j < NB; j++) {
        double w = flexsat_omega[j];
        double phi[4];           /* Phi_11, Phi_12, Phi_21, Phi_22 */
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
            phi[1] = decay * h * sinc;                 /* sin(c) / w_d */
            phi[2] = -(w * w) * phi[1];
            phi[3] = decay * (cosine - a * sinc);
            /* 1 - phi11 = [1 - e^-a (1 + a)] + a e^-a (1 - sinc c) + 2 e^-a sin^2(c/2) */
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
    return -1;
}

/* One step of every block into q_next, v_next; returns -1, or the first state that is not finite (then
 * also in x_next, for the message).  For each block the same operations in the same order as the plain
 * per-block loop (q' = Phi_11 q + Phi_12 dq, then q' += (Gamma_1 b_j)_i u_i for i = 0, 1, ...; dq' the
 * same), so the same values to the bit, as vector updates over the blocks, four inputs at a time. */
static int advance(Instance *s) {
    int j, i, k, finite = 1;
    for (j = 0; j < NB; j++) {
        const double q = s->d.x[2 * j], v = s->d.x[2 * j + 1];
        s->q_next[j] = s->phi11[j] * q + s->phi12[j] * v;
        s->v_next[j] = s->phi21[j] * q + s->phi22[j] * v;
    }
    for (; j < NBP; j++) s->q_next[j] = s->v_next[j] = 0.0;
    for (i = 0; i + 4 <= NU; i += 4) {
        const double u0 = s->d.u[i], u1 = s->d.u[i + 1], u2 = s->d.u[i + 2], u3 = s->d.u[i + 3];
        for (j = 0; j < NBP; j++) {
            s->q_next[j] = (((s->q_next[j] + s->gamma_b_q[i][j] * u0) + s->gamma_b_q[i + 1][j] * u1)
                            + s->gamma_b_q[i + 2][j] * u2) + s->gamma_b_q[i + 3][j] * u3;
            s->v_next[j] = (((s->v_next[j] + s->gamma_b_v[i][j] * u0) + s->gamma_b_v[i + 1][j] * u1)
                            + s->gamma_b_v[i + 2][j] * u2) + s->gamma_b_v[i + 3][j] * u3;
        }
    }
    for (; i < NU; i++) {
        const double u = s->d.u[i];
        for (j = 0; j < NBP; j++) {
            s->q_next[j] += s->gamma_b_q[i][j] * u;
            s->v_next[j] += s->gamma_b_v[i][j] * u;
        }
    }
    for (j = 0; j < NBP; j++)        /* false for inf and NaN */
        finite &= (fabs(s->q_next[j]) <= DBL_MAX) & (fabs(s->v_next[j]) <= DBL_MAX);
    if (finite) return -1;
    for (j = 0; j < NB; j++) {
        s->x_next[2 * j] = s->q_next[j];
        s->x_next[2 * j + 1] = s->v_next[j];
    }
    for (k = 0; k < NX; k++)
        if (!is_finite(s->x_next[k])) return k;
    return -1;
}

/* Take the step advance() computed. */
static void commit_step(Instance *s) {
    int j;
    for (j = 0; j < NB; j++) {
        s->d.x[2 * j] = s->q_next[j];
        s->d.x[2 * j + 1] = s->v_next[j];
    }
}

/* -- value references ---------------------------------------------------------- */

enum { VAR_NONE, VAR_ZETA, VAR_INPUT, VAR_OUTPUT, VAR_CONSTANT, VAR_STATE, VAR_DERIVATIVE };

static int in_range(fmi2ValueReference vr, unsigned first, unsigned count, int *index) {
    if (vr < first || vr >= first + count) return 0;
    *index = (int)(vr - first);
    return 1;
}

static int real_kind(fmi2ValueReference vr, int *index) {
    *index = 0;
    if (vr == FLEXSAT_VR_ZETA) return VAR_ZETA;
    if (in_range(vr, FLEXSAT_VR_INPUT0, NU, index)) return VAR_INPUT;
    if (in_range(vr, FLEXSAT_VR_OUTPUT0, NY, index)) return VAR_OUTPUT;
    if (in_range(vr, FLEXSAT_VR_CONSTANT0, NC, index)) return VAR_CONSTANT;
    if (in_range(vr, FLEXSAT_VR_STATE0, NX, index)) return VAR_STATE;
    if (in_range(vr, FLEXSAT_VR_DERIVATIVE0, NX, index)) return VAR_DERIVATIVE;
    *index = -1;
    return VAR_NONE;
}

static const char *real_name(int kind, int index) {
    switch (kind) {
    case VAR_ZETA: return "zeta";
    case VAR_INPUT: return flexsat_input_names[index];
    case VAR_OUTPUT: return flexsat_output_names[index];
    case VAR_CONSTANT: return flexsat_constant_names[index];
    case VAR_STATE: return flexsat_state_names[index];
    case VAR_DERIVATIVE: return flexsat_derivative_names[index];
    default: return "?";
    }
}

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
    s->magic = INSTANCE_MAGIC;
    s->type = fmuType;
    s->logger = functions->logger;
    s->allocate = functions->allocateMemory;
    s->release = functions->freeMemory;
    s->environment = functions->componentEnvironment;
    s->logging_on = loggingOn ? 1 : 0;
    s->log_calls = s->logging_on;
    s->log_errors = s->log_warnings = s->log_discards = 1;
    set_start_values(s);
    set_layout(s);
    s->d.mode = MODE_INSTANTIATED;
    log_call(s, "fmi2Instantiate: %s instance of %s", fmuType == fmi2ModelExchange ? "Model Exchange"
             : "Co-Simulation", FLEXSAT_MODEL_IDENTIFIER);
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
    s->d.mode = s->type == fmi2ModelExchange ? MODE_EVENT : MODE_STEP_COMPLETE;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    GET_INSTANCE("fmi2Terminate", MODE_EVENT | MODE_CONTINUOUS | MODE_STEP_COMPLETE)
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
        kind = real_kind(vr[k], &index);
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
                          real_name(kind, index), number(value[k], a, sizeof a),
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
    int index, kind;
    char a[40];
    GET_INSTANCE("fmi2SetReal", MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS
                 | MODE_STEP_COMPLETE)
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
    for (k = 0; k < nvr; k++) {
        kind = real_kind(vr[k], &index);
        switch (kind) {
        case VAR_INPUT:
            if (!is_finite(value[k]))
                return fail(s, "fmi2SetReal: %s = %s must be a finite number (value not taken)",
                            real_name(kind, index), number(value[k], a, sizeof a));
            break;
        case VAR_ZETA:
            if (!(s->d.mode & (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_EVENT | MODE_STEP_COMPLETE)))
                return fail(s, "fmi2SetReal: zeta is a tunable parameter: it can be set before and during "
                               "initialization, in event mode or between steps, not in %s",
                            mode_name(s->d.mode));
            if (!zeta_in_range(value[k]))
                return fail(s, "fmi2SetReal: zeta = %s out of range [0, 1) (value not taken)",
                            number(value[k], a, sizeof a));
            break;
        case VAR_STATE:
            if (!(s->d.mode & (MODE_INSTANTIATED | MODE_INITIALIZATION)))
                return fail(s, "fmi2SetReal: %s is a continuous state: its start value can be set only "
                               "before or during initialization (use fmi2SetContinuousStates), not in %s",
                            real_name(kind, index), mode_name(s->d.mode));
            if (!is_finite(value[k]))
                return fail(s, "fmi2SetReal: %s = %s must be a finite number (value not taken)",
                            real_name(kind, index), number(value[k], a, sizeof a));
            if (index / 2 >= kept_blocks(&s->d) && value[k] != 0.0)
                return fail(s, "fmi2SetReal: %s = %s: flexible mode %d is dropped by n_modes = %d (accepted "
                               "range 0 .. %d), its states are held at 0 (value not taken)",
                            real_name(kind, index), number(value[k], a, sizeof a),
                            index / 2 - FLEXSAT_N_RIGID + 1, s->d.n_modes, FLEXSAT_N_FLEXIBLE);
            break;
        case VAR_OUTPUT:
        case VAR_DERIVATIVE:
            return fail(s, "fmi2SetReal: %s is computed by the FMU and cannot be set", real_name(kind, index));
        case VAR_CONSTANT:
            return fail(s, "fmi2SetReal: %s is a constant built into the generated code of this FMU; "
                           "rebuild the FMU to change it", real_name(kind, index));
        default:
            if (vr[k] == FLEXSAT_VR_N_MODES)
                return fail(s, "fmi2SetReal: n_modes = %s: n_modes is an Integer parameter, set by fmi2SetInteger "
                               "to an integer in 0 .. %d (value not taken)", number(value[k], a, sizeof a),
                            FLEXSAT_N_FLEXIBLE);
            return fail(s, "fmi2SetReal: vr[%u] = %u is not the value reference of a Real variable",
                        (unsigned)k, (unsigned)vr[k]);
        }
    }
    for (k = 0; k < nvr; k++) {
        kind = real_kind(vr[k], &index);
        if (kind == VAR_INPUT) s->d.u[index] = value[k];
        else if (kind == VAR_ZETA) s->d.zeta = value[k];
        else s->d.x[index] = index / 2 >= kept_blocks(&s->d) ? 0.0 : value[k];   /* a dropped block's: +0 */
    }
    return fmi2OK;
}

/* n_modes, the only Integer: a fixed parameter, set before or during initialization; every value is
 * checked before one is taken (a refused call changes nothing). */
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    size_t k;
    int m;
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
    for (k = 2 * (size_t)(FLEXSAT_N_RIGID + m); k < NX; k++)
        if (s->d.x[k] != 0.0)
            return fail(s, "fmi2SetInteger: n_modes = %d (accepted range 0 .. %d) would drop flexible mode %d, "
                           "whose state %s = %s is not 0 (the states of a dropped mode are held at 0; value "
                           "not taken)", m, FLEXSAT_N_FLEXIBLE, (int)(k / 2) - FLEXSAT_N_RIGID + 1,
                        flexsat_state_names[k], number(s->d.x[k], a, sizeof a));
    s->d.n_modes = m;
    use_n_modes(s);
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    GET_INSTANCE("fmi2SetBoolean", MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_EVENT | MODE_STEP_COMPLETE)
    (void)value;
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2SetBoolean", "vr[]")
    return fail(s, "fmi2SetBoolean: vr[0] = %u: this FMU has no Boolean variables", (unsigned)vr[0]);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    GET_INSTANCE("fmi2SetString", MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_EVENT | MODE_STEP_COMPLETE)
    (void)value;
    if (nvr == 0) return fmi2OK;
    NOT_NULL(vr, "fmi2SetString", "vr[]")
    return fail(s, "fmi2SetString: vr[0] = %u: this FMU has no String variables", (unsigned)vr[0]);
}

/* -- FMU state ----------------------------------------------------------------------------- */

static int mode_valid_for(fmi2Type type, int mode) {
    int common = MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_TERMINATED | MODE_ERROR;
    int own = type == fmi2ModelExchange ? (MODE_EVENT | MODE_CONTINUOUS) : MODE_STEP_COMPLETE;
    return (mode & (common | own)) != 0 && (mode & (mode - 1)) == 0;
}

/* NULL if `d` is a consistent state for an instance of `type`, else what is wrong. */
static const char *check_dynamic(const Dynamic *d, fmi2Type type) {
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

static SavedState *saved_of(fmi2FMUstate state) {
    SavedState *p = (SavedState *)state;
    if (!p || p->magic != STATE_MAGIC) return NULL;
    return p;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    SavedState *p;
    GET_INSTANCE("fmi2GetFMUstate", MODE_ANY)
    NOT_NULL(FMUstate, "fmi2GetFMUstate", "FMUstate")
    if (*FMUstate) {
        p = saved_of(*FMUstate);
        if (!p) return fail(s, "fmi2GetFMUstate: *FMUstate is neither NULL nor an FMU state of this FMU");
    } else {
        p = (SavedState *)s->allocate(1, sizeof(SavedState));
        if (!p) return fail(s, "fmi2GetFMUstate: out of memory");
        p->magic = STATE_MAGIC;
    }
    p->type = s->type;
    p->d = s->d;
    *FMUstate = p;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    SavedState *p;
    const char *problem;
    GET_INSTANCE("fmi2SetFMUstate", MODE_ANY)
    p = saved_of(FMUstate);
    if (!p) return fail(s, "fmi2SetFMUstate: FMUstate is not an FMU state of this FMU (NULL or freed?)");
    if (p->type != s->type)
        return fail(s, "fmi2SetFMUstate: the FMU state was taken from a %s instance; this instance is %s",
                    p->type == fmi2ModelExchange ? "Model Exchange" : "Co-Simulation",
                    s->type == fmi2ModelExchange ? "Model Exchange" : "Co-Simulation");
    problem = check_dynamic(&p->d, s->type);
    if (problem) return fail(s, "fmi2SetFMUstate: invalid FMU state: %s", problem);
    s->d = p->d;
    use_n_modes(s);
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    SavedState *p;
    GET_INSTANCE("fmi2FreeFMUstate", MODE_ANY)
    NOT_NULL(FMUstate, "fmi2FreeFMUstate", "FMUstate")
    if (!*FMUstate) return fmi2OK;
    p = saved_of(*FMUstate);
    if (!p) return fail(s, "fmi2FreeFMUstate: *FMUstate is not an FMU state of this FMU");
    p->magic = FREED_MAGIC;
    s->release(p);
    *FMUstate = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    GET_INSTANCE("fmi2SerializedFMUstateSize", MODE_ANY)
    NOT_NULL(size, "fmi2SerializedFMUstateSize", "size")
    if (!saved_of(FMUstate)) return fail(s, "fmi2SerializedFMUstateSize: FMUstate is not an FMU state of this FMU");
    *size = SERIAL_SIZE;
    return fmi2OK;
}

/* header integers and doubles are in native byte order; the byte-order mark detects a foreign one */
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

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    SavedState *p;
    unsigned char *out = (unsigned char *)serializedState;
    size_t at = 0;
    int k;
    char guid[SERIAL_GUID_SIZE];
    GET_INSTANCE("fmi2SerializeFMUstate", MODE_ANY)
    p = saved_of(FMUstate);
    if (!p) return fail(s, "fmi2SerializeFMUstate: FMUstate is not an FMU state of this FMU");
    NOT_NULL(serializedState, "fmi2SerializeFMUstate", "serializedState")
    if (size != SERIAL_SIZE)
        return fail(s, "fmi2SerializeFMUstate: size = %u, but a serialized state has %u bytes "
                       "(fmi2SerializedFMUstateSize)", (unsigned)size, (unsigned)SERIAL_SIZE);
    memset(out, 0, size);
    memcpy(out, SERIAL_MAGIC, 8);
    at = 8;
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
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    const unsigned char *in = (const unsigned char *)serializedState;
    size_t at = 8;
    uint32_t version, order, total, states, type, modes;
    char guid[SERIAL_GUID_SIZE];
    SavedState decoded, *p;
    const char *problem;
    int k;
    GET_INSTANCE("fmi2DeSerializeFMUstate", MODE_ANY)
    NOT_NULL(serializedState, "fmi2DeSerializeFMUstate", "serializedState")
    NOT_NULL(FMUstate, "fmi2DeSerializeFMUstate", "FMUstate")
    if (size < SERIAL_HEADER_SIZE || memcmp(in, SERIAL_MAGIC, 8) != 0)
        return fail(s, "fmi2DeSerializeFMUstate: not a serialized state of a flexsat native FMU "
                       "(%u bytes, no header)", (unsigned)size);
    version = get_u32(in, &at);
    order = get_u32(in, &at);
    total = get_u32(in, &at);
    states = get_u32(in, &at);
    type = get_u32(in, &at);
    memset(&decoded, 0, sizeof decoded);
    decoded.d.mode = (int)get_u32(in, &at);  /* checked by check_dynamic */
    modes = get_u32(in, &at);
    decoded.d.n_modes = modes <= (uint32_t)FLEXSAT_N_FLEXIBLE ? (int)modes : -1;  /* -1: refused there */
    memcpy(guid, in + at, SERIAL_GUID_SIZE);
    guid[SERIAL_GUID_SIZE - 1] = '\0';
    at += SERIAL_GUID_SIZE;
    if (version != SERIAL_VERSION)
        return fail(s, "fmi2DeSerializeFMUstate: serialization version %u, this FMU reads version %u",
                    (unsigned)version, SERIAL_VERSION);
    if (order != SERIAL_BYTE_ORDER)
        return fail(s, "fmi2DeSerializeFMUstate: the state was serialized with another byte order");
    if (strcmp(guid, FLEXSAT_GUID) != 0)
        return fail(s, "fmi2DeSerializeFMUstate: the state belongs to another FMU (guid \"%s\", this FMU "
                       "\"%s\")", guid, FLEXSAT_GUID);
    if (total != SERIAL_SIZE || size != SERIAL_SIZE || states != (unsigned)NX)
        return fail(s, "fmi2DeSerializeFMUstate: size = %u bytes (header: %u bytes, %u states); this FMU "
                       "expects %u bytes, %u states", (unsigned)size, (unsigned)total, (unsigned)states,
                    (unsigned)SERIAL_SIZE,
                    (unsigned)NX);
    if (type != (unsigned)fmi2ModelExchange && type != (unsigned)fmi2CoSimulation)
        return fail(s, "fmi2DeSerializeFMUstate: invalid interface type %u", (unsigned)type);
    decoded.magic = STATE_MAGIC;
    decoded.type = (fmi2Type)type;
    decoded.d.time = get_double(in, &at);
    decoded.d.zeta = get_double(in, &at);
    for (k = 0; k < NU; k++) decoded.d.u[k] = get_double(in, &at);
    for (k = 0; k < NX; k++) decoded.d.x[k] = get_double(in, &at);
    problem = check_dynamic(&decoded.d, decoded.type);
    if (problem) return fail(s, "fmi2DeSerializeFMUstate: invalid FMU state: %s", problem);
    if (*FMUstate) {
        p = saved_of(*FMUstate);
        if (!p) return fail(s, "fmi2DeSerializeFMUstate: *FMUstate is neither NULL nor an FMU state of this FMU");
    } else {
        p = (SavedState *)s->allocate(1, sizeof(SavedState));
        if (!p) return fail(s, "fmi2DeSerializeFMUstate: out of memory");
    }
    *p = decoded;
    *FMUstate = p;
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
    GET_TYPED_INSTANCE("fmi2EnterEventMode", fmi2ModelExchange, MODE_EVENT | MODE_CONTINUOUS)
    s->d.mode = MODE_EVENT;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo) {
    GET_TYPED_INSTANCE("fmi2NewDiscreteStates", fmi2ModelExchange, MODE_EVENT)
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
    GET_TYPED_INSTANCE("fmi2EnterContinuousTimeMode", fmi2ModelExchange, MODE_EVENT)
    s->d.mode = MODE_CONTINUOUS;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    GET_TYPED_INSTANCE("fmi2CompletedIntegratorStep", fmi2ModelExchange, MODE_CONTINUOUS)
    (void)noSetFMUStatePriorToCurrentPoint;
    NOT_NULL(enterEventMode, "fmi2CompletedIntegratorStep", "enterEventMode")
    NOT_NULL(terminateSimulation, "fmi2CompletedIntegratorStep", "terminateSimulation")
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    char a[40];
    GET_TYPED_INSTANCE("fmi2SetTime", fmi2ModelExchange, MODE_EVENT | MODE_CONTINUOUS)
    if (!is_finite(time)) return fail(s, "fmi2SetTime: time = %s must be a finite number", number(time, a, sizeof a));
    s->d.time = time;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    size_t k;
    char a[40];
    GET_TYPED_INSTANCE("fmi2SetContinuousStates", fmi2ModelExchange, MODE_CONTINUOUS)
    if (nx != NX) return fail(s, "fmi2SetContinuousStates: nx = %u, this FMU has %u continuous states",
                              (unsigned)nx, (unsigned)NX);
    NOT_NULL(x, "fmi2SetContinuousStates", "x[]")
    for (k = 0; k < nx; k++)
        if (!is_finite(x[k]))
            return fail(s, "fmi2SetContinuousStates: x[%u] (%s) = %s must be a finite number (states not taken)",
                        (unsigned)k, flexsat_state_names[k], number(x[k], a, sizeof a));
    for (k = 0; k < nx; k++) s->d.x[k] = x[k];
    for (k = 2 * (size_t)kept_blocks(&s->d); k < nx; k++) s->d.x[k] = 0.0;  /* dropped by n_modes: held at 0 */
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    size_t k;
    char a[40];
    GET_TYPED_INSTANCE("fmi2GetDerivatives", fmi2ModelExchange, MODE_ME_READABLE)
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
    GET_TYPED_INSTANCE("fmi2GetEventIndicators", fmi2ModelExchange, MODE_ME_READABLE)
    (void)eventIndicators;
    if (ni != 0) return fail(s, "fmi2GetEventIndicators: ni = %u, this FMU has no event indicators", (unsigned)ni);
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    size_t k;
    GET_TYPED_INSTANCE("fmi2GetContinuousStates", fmi2ModelExchange, MODE_ME_READABLE)
    if (nx != NX) return fail(s, "fmi2GetContinuousStates: nx = %u, this FMU has %u continuous states",
                              (unsigned)nx, (unsigned)NX);
    NOT_NULL(x, "fmi2GetContinuousStates", "x[]")
    for (k = 0; k < nx; k++) x[k] = s->d.x[k];
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    size_t k;
    GET_TYPED_INSTANCE("fmi2GetNominalsOfContinuousStates", fmi2ModelExchange,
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
    GET_TYPED_INSTANCE("fmi2SetRealInputDerivatives", fmi2CoSimulation, MODE_ANY)
    (void)vr; (void)order; (void)value;
    if (nvr == 0) return fmi2OK;
    return fail(s, "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs = false: inputs are "
                   "held over each step)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    GET_TYPED_INSTANCE("fmi2GetRealOutputDerivatives", fmi2CoSimulation, MODE_ANY)
    (void)vr; (void)order; (void)value;
    if (nvr == 0) return fmi2OK;
    return fail(s, "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder = 0)");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    char a[40], b[40], w[40];
    double h = communicationStepSize, end;
    int j, k;
    GET_TYPED_INSTANCE("fmi2DoStep", fmi2CoSimulation, MODE_STEP_COMPLETE)
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!(is_finite(h) && h > 0))
        return fail(s, "fmi2DoStep: communicationStepSize = %s must be a finite number > 0", number(h, a, sizeof a));
    if (!is_finite(currentCommunicationPoint))
        return fail(s, "fmi2DoStep: currentCommunicationPoint = %s must be a finite number",
                    number(currentCommunicationPoint, a, sizeof a));
    /* overflow: refused before anything changes, the instance stays as it was (see the top of this file) */
    end = currentCommunicationPoint + h;
    if (!is_finite(end))
        return refuse(s, "fmi2DoStep: currentCommunicationPoint + communicationStepSize = %s + %s is not finite "
                         "(overflow); step refused, the instance is unchanged",
                      number(currentCommunicationPoint, a, sizeof a), number(h, b, sizeof b));
    if (!s->cache_valid || s->cache_h != h || s->cache_zeta != s->d.zeta) {
        j = compute_zoh(s, h);
        if (j >= 0)
            return refuse(s, "fmi2DoStep: communicationStepSize = %s is too large: the exact zero-order hold of "
                             "the mode of %s, %s (w = %s rad/s) is not finite (overflow); step refused, the "
                             "instance is unchanged (retry with a smaller step)", number(h, a, sizeof a),
                          flexsat_state_names[2 * j], flexsat_state_names[2 * j + 1],
                          number(flexsat_omega[j], w, sizeof w));
    }
    k = advance(s);
    if (k >= 0)
        return refuse(s, "fmi2DoStep: the step of communicationStepSize = %s from t = %s makes %s = %s (overflow); "
                         "step refused, the instance is unchanged (retry with a smaller step)",
                      number(h, a, sizeof a), number(currentCommunicationPoint, b, sizeof b),
                      flexsat_state_names[k], number(s->x_next[k], w, sizeof w));
    commit_step(s);
    s->d.time = end;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    GET_TYPED_INSTANCE("fmi2CancelStep", fmi2CoSimulation, MODE_ANY)
    return fail(s, "fmi2CancelStep: fmi2DoStep never returns fmi2Pending here: there is no step to cancel");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s_, fmi2Status *value) {
    GET_TYPED_INSTANCE("fmi2GetStatus", fmi2CoSimulation, MODE_ANY)
    (void)value;
    return discard(s, "fmi2GetStatus: status kind %d is not provided (fmi2DoStep is synchronous, never "
                      "fmi2Pending)", (int)s_);
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s_, fmi2Real *value) {
    GET_TYPED_INSTANCE("fmi2GetRealStatus", fmi2CoSimulation, MODE_STEP_COMPLETE | MODE_TERMINATED)
    NOT_NULL(value, "fmi2GetRealStatus", "value")
    if (s_ != fmi2LastSuccessfulTime)
        return discard(s, "fmi2GetRealStatus: status kind %d is not provided (only fmi2LastSuccessfulTime)",
                       (int)s_);
    *value = s->d.time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s_, fmi2Integer *value) {
    GET_TYPED_INSTANCE("fmi2GetIntegerStatus", fmi2CoSimulation, MODE_ANY)
    (void)value;
    return discard(s, "fmi2GetIntegerStatus: status kind %d is not provided (no Integer status)", (int)s_);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s_, fmi2Boolean *value) {
    GET_TYPED_INSTANCE("fmi2GetBooleanStatus", fmi2CoSimulation, MODE_STEP_COMPLETE | MODE_TERMINATED)
    NOT_NULL(value, "fmi2GetBooleanStatus", "value")
    if (s_ != fmi2Terminated)
        return discard(s, "fmi2GetBooleanStatus: status kind %d is not provided (only fmi2Terminated)",
                       (int)s_);
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s_, fmi2String *value) {
    GET_TYPED_INSTANCE("fmi2GetStringStatus", fmi2CoSimulation, MODE_ANY)
    (void)value;
    return discard(s, "fmi2GetStringStatus: status kind %d is not provided (fmi2DoStep is synchronous, never "
                      "fmi2Pending)", (int)s_);
}
