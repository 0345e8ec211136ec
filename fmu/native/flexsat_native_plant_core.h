/*
 * flexsat_native_plant_core.h -- the native plant FMU's model, whatever the FMI version: the instance and
 * its evolving data, the use of the modal data (outputs C x, Model Exchange derivatives, the truncation
 * to n_modes), the exact zero-order-hold step of every mode, the value checks, the FMU-state copy and
 * its serialization, and the instance bookkeeping.  Included by flexsat_native_plant.c (FMI 2.0) and
 * flexsat_native_plant_fmi3.c (FMI 3.0), which keep only their FMI API layer (status and callback types,
 * logging, the calling sequence, the FMI functions); fmu/native.py ships it in the sources/ of both FMUs
 * and puts it in their GUID fingerprint.  One text for both builds: a fix reaches both, and their
 * Co-Simulations give the same doubles because they run the same code.
 *
 * The template includes it after modal_data.h, having defined INSTANCE_MAGIC, STATE_MAGIC, SERIAL_MAGIC,
 * SERIAL_VERSION, the type `Callbacks` (what it keeps of the importer's callbacks) and the words of its FMI
 * version in the messages written here: FMI_PREFIX ("fmi2"), REAL_NAME and INTEGER_NAME (its types of zeta
 * and n_modes), VR_NAME (its setters' value-reference argument), STEP_WHEN (when zeta can be set in
 * Co-Simulation), SERIAL_FMU_NAME and TOKEN_NAME (its FMU and its GUID in a serialized state's messages),
 * STATE_NAME (its FMU-state argument), STEP_MODE_NAME and ERROR_STATE_NAME (its names of Co-Simulation's
 * step mode and of the error state).
 * A message written here has no function name: the template's fail() puts its own before it.
 */

#define NB FLEXSAT_N_BLOCKS
#define NX FLEXSAT_N_STATES
#define NU FLEXSAT_N_INPUTS
#define NY FLEXSAT_N_OUTPUTS
#define NC FLEXSAT_N_REAL_CONSTANTS
/* NB and NY rounded up to a multiple of 4: the per-step loops run over whole vectors (zero padding) */
#define NBP ((NB + 3) / 4 * 4)
#define NYP ((NY + 3) / 4 * 4)
#define TEXT_(x) #x
#define TEXT(x) TEXT_(x)         /* a macro's value as a string literal */

#define FREED_MAGIC 0xdeadf1e5u
#define MESSAGE_SIZE 640

/* a serialized FMU state: magic (SERIAL_MAGIC, 8 bytes with its NUL), version, byte-order mark, size,
 * number of states, interface type, mode, n_modes, GUID, then the doubles: time, zeta, inputs, states */
#define SERIAL_BYTE_ORDER 0x01020304u
#define SERIAL_GUID_SIZE 48
#define SERIAL_HEADER_SIZE (8 + 7 * 4 + SERIAL_GUID_SIZE)
#define SERIAL_SIZE (SERIAL_HEADER_SIZE + 8 * (2 + NU + NX))

/* -- modes of the state machine (FMI 2.0 and 3.0 have the same ones here) ------------------ */
enum {
    MODE_INSTANTIATED = 1 << 0,
    MODE_INITIALIZATION = 1 << 1,
    MODE_EVENT = 1 << 2,          /* Model Exchange */
    MODE_CONTINUOUS = 1 << 3,     /* Model Exchange */
    MODE_STEP = 1 << 4,           /* Co-Simulation: step complete (FMI 2.0), step mode (FMI 3.0) */
    MODE_TERMINATED = 1 << 5,
    MODE_ERROR = 1 << 6
};
#define MODE_ANY (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS | MODE_STEP \
                  | MODE_TERMINATED | MODE_ERROR)
/* Model Exchange: where states, derivatives and event indicators can be read */
#define MODE_ME_READABLE (MODE_INITIALIZATION | MODE_EVENT | MODE_CONTINUOUS | MODE_TERMINATED | MODE_ERROR)
#define MODE_READABLE (MODE_ME_READABLE | MODE_STEP)

/* the interface type of an instance (the values of fmi2ModelExchange and fmi2CoSimulation: a serialized
 * state holds it) */
enum { TYPE_ME = 0, TYPE_CS = 1 };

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
    int type;
    Dynamic d;
} SavedState;

typedef struct {
    unsigned magic;
    int type;                /* TYPE_ME or TYPE_CS */
    char *name;
    Callbacks callbacks;     /* the template's: logger, memory functions, environment */
    int logging_on;
    int log_errors;          /* category logStatusError (on unless turned off) */
    int log_calls;           /* category logCalls */
    int log_warnings;        /* category logStatusWarning (on unless turned off) */
    int log_discards;        /* category logStatusDiscard (FMI 2.0 only: shown in debug mode only, 2.1.3) */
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
    double y[NYP];           /* every output, computed by fmi2GetReal or fmi3GetFloat64 when it reads several */
} Instance;

/* -- helpers ---------------------------------------------------------------------------------- */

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
    case MODE_STEP: return STEP_MODE_NAME;
    case MODE_TERMINATED: return "terminated";
    case MODE_ERROR: return ERROR_STATE_NAME;
    default: return "unknown";
    }
}

static const char *type_name(int type) {
    return type == TYPE_ME ? "Model Exchange" : "Co-Simulation";
}

/* The instance behind `c`, or NULL (a NULL or foreign pointer: nothing can be logged). */
static Instance *instance_of(void *c) {
    Instance *s = (Instance *)c;
    if (!s || s->magic != INSTANCE_MAGIC) return NULL;
    return s;
}

/* Why a call of `function` is not allowed now: NULL if it is, else what is wrong in problem[MESSAGE_SIZE]
 * (the template then logs it and enters the error state).  type: the function's interface type (TYPE_ME,
 * TYPE_CS), or -1 for a function of both; modes: the modes it is allowed in (the calling sequence). */
static const char *call_problem(const Instance *s, const char *function, int type, int modes, char *problem) {
    if (type >= 0 && s->type != type)
        snprintf(problem, MESSAGE_SIZE, "%s is a %s function; this instance was instantiated for %s", function,
                 type_name(type), type_name(s->type));
    else if (!(s->d.mode & modes))
        snprintf(problem, MESSAGE_SIZE, "%s: not allowed in %s (illegal call sequence)", function,
                 mode_name(s->d.mode));
    else return NULL;
    return problem;
}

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

/* After s->d.n_modes may have changed (set by the importer, an FMU state restored, a reset): the layout for it. */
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

/* Compute the step's factors for step h unless those of the last step still hold (the same h and zeta;
 * use_n_modes invalidates them when n_modes changes).  Returns -1, or the first block whose factors are
 * not finite (overflow). */
static int prepare_step(Instance *s, double h) {
    if (s->cache_valid && s->cache_h == h && s->cache_zeta == s->d.zeta) return -1;
    return compute_zoh(s, h);
}

/* The result of do_step: taken, refused as a bad request (the template enters the error state), or refused
 * because it would overflow (the instance left exactly as it was, so that the importer can retry). */
enum { STEP_TAKEN, STEP_BAD, STEP_OVERFLOW };

/* A Co-Simulation step from time t of size h, the inputs held: STEP_TAKEN (the states and the time at its
 * end), or STEP_BAD or STEP_OVERFLOW with what is wrong in problem[MESSAGE_SIZE] and nothing changed. */
static int do_step(Instance *s, double t, double h, char *problem) {
    char a[40], b[40], w[40];
    double end;
    int j, k;
    if (!(is_finite(h) && h > 0)) {
        snprintf(problem, MESSAGE_SIZE, "communicationStepSize = %s must be a finite number > 0",
                 number(h, a, sizeof a));
        return STEP_BAD;
    }
    if (!is_finite(t)) {
        snprintf(problem, MESSAGE_SIZE, "currentCommunicationPoint = %s must be a finite number",
                 number(t, a, sizeof a));
        return STEP_BAD;
    }
    /* overflow: refused before anything changes, the instance stays as it was */
    end = t + h;
    if (!is_finite(end)) {
        snprintf(problem, MESSAGE_SIZE, "currentCommunicationPoint + communicationStepSize = %s + %s is not finite "
                 "(overflow); step refused, the instance is unchanged", number(t, a, sizeof a),
                 number(h, b, sizeof b));
        return STEP_OVERFLOW;
    }
    j = prepare_step(s, h);
    if (j >= 0) {
        snprintf(problem, MESSAGE_SIZE, "communicationStepSize = %s is too large: the exact zero-order hold of the "
                 "mode of %s, %s (w = %s rad/s) is not finite (overflow); step refused, the instance is unchanged "
                 "(retry with a smaller step)", number(h, a, sizeof a), flexsat_state_names[2 * j],
                 flexsat_state_names[2 * j + 1], number(flexsat_omega[j], w, sizeof w));
        return STEP_OVERFLOW;
    }
    k = advance(s);
    if (k >= 0) {
        snprintf(problem, MESSAGE_SIZE, "the step of communicationStepSize = %s from t = %s makes %s = %s "
                 "(overflow); step refused, the instance is unchanged (retry with a smaller step)",
                 number(h, a, sizeof a), number(t, b, sizeof b), flexsat_state_names[k],
                 number(s->x_next[k], w, sizeof w));
        return STEP_OVERFLOW;
    }
    commit_step(s);
    s->d.time = end;
    return STEP_TAKEN;
}

/* Continuous states set by the importer (checked finite): a block dropped by n_modes is held at 0 whatever
 * it is given (a solver's perturbation has no effect). */
static void set_states(Instance *s, const double x[]) {
    int k;
    for (k = 0; k < NX; k++) s->d.x[k] = x[k];
    for (k = 2 * kept_blocks(&s->d); k < NX; k++) s->d.x[k] = 0.0;
}

/* The first state that n_modes = m would drop and that is not 0, or -1 (every such state 0: m can be taken). */
static int dropped_state_not_zero(const Instance *s, int m) {
    int k;
    for (k = 2 * (FLEXSAT_N_RIGID + m); k < NX; k++)
        if (s->d.x[k] != 0.0) return k;
    return -1;
}

/* A new instance (its memory allocated, its name copied by the template): start values, layout, logging. */
static void init_instance(Instance *s, int type, int logging_on) {
    s->magic = INSTANCE_MAGIC;
    s->type = type;
    s->logging_on = logging_on ? 1 : 0;
    s->log_calls = s->logging_on;
    s->log_errors = s->log_warnings = s->log_discards = 1;
    set_start_values(s);
    set_layout(s);
    s->d.mode = MODE_INSTANTIATED;
}

/* -- value references ---------------------------------------------------------------------- */

/* VAR_TIME: FMI 3.0's independent variable (the 2.0 build has no variable for it) */
enum { VAR_NONE, VAR_ZETA, VAR_INPUT, VAR_OUTPUT, VAR_CONSTANT, VAR_STATE, VAR_DERIVATIVE, VAR_TIME };

static int in_range(unsigned vr, unsigned first, unsigned count, int *index) {
    if (vr < first || vr >= first + count) return 0;
    *index = (int)(vr - first);
    return 1;
}

/* The kind of the Real (Float64) variable of value reference vr and its index in its array, or VAR_NONE. */
static int variable_kind(unsigned vr, int *index) {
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

static const char *variable_name(int kind, int index) {
    switch (kind) {
    case VAR_ZETA: return "zeta";
    case VAR_TIME: return "time";
    case VAR_INPUT: return flexsat_input_names[index];
    case VAR_OUTPUT: return flexsat_output_names[index];
    case VAR_CONSTANT: return flexsat_constant_names[index];
    case VAR_STATE: return flexsat_state_names[index];
    case VAR_DERIVATIVE: return flexsat_derivative_names[index];
    default: return "?";
    }
}

/* -- setting a Real (Float64) variable ----------------------------------------------------- */

/* What is wrong with setting the Real (FMI 3.0: Float64) variable of value reference vr, the k-th of the
 * call, to `value` now, written into problem[MESSAGE_SIZE] (the template's message prefixes its function's
 * name); NULL if the value can be taken (set_real).  Every value of a call is checked before one is taken:
 * a refused call changes nothing. */
static const char *check_real(const Instance *s, unsigned vr, size_t k, double value, char *problem) {
    char a[40];
    int index, kind = variable_kind(vr, &index);
    const char *name = variable_name(kind, index);
    switch (kind) {
    case VAR_INPUT:
        if (!is_finite(value))
            snprintf(problem, MESSAGE_SIZE, "%s = %s must be a finite number (value not taken)", name,
                     number(value, a, sizeof a));
        else return NULL;
        break;
    case VAR_ZETA:
        if (!(s->d.mode & (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_EVENT | MODE_STEP)))
            snprintf(problem, MESSAGE_SIZE, "zeta is a tunable parameter: it can be set before and during "
                     "initialization, in event mode or " STEP_WHEN ", not in %s", mode_name(s->d.mode));
        else if (!zeta_in_range(value))
            snprintf(problem, MESSAGE_SIZE, "zeta = %s out of range [0, 1) (value not taken)",
                     number(value, a, sizeof a));
        else return NULL;
        break;
    case VAR_STATE:
        if (!(s->d.mode & (MODE_INSTANTIATED | MODE_INITIALIZATION)))
            snprintf(problem, MESSAGE_SIZE, "%s is a continuous state: its start value can be set only before or "
                     "during initialization (use " FMI_PREFIX "SetContinuousStates), not in %s", name,
                     mode_name(s->d.mode));
        else if (!is_finite(value))
            snprintf(problem, MESSAGE_SIZE, "%s = %s must be a finite number (value not taken)", name,
                     number(value, a, sizeof a));
        else if (index / 2 >= kept_blocks(&s->d) && value != 0.0)
            snprintf(problem, MESSAGE_SIZE, "%s = %s: flexible mode %d is dropped by n_modes = %d (accepted range "
                     "0 .. %d), its states are held at 0 (value not taken)", name, number(value, a, sizeof a),
                     index / 2 - FLEXSAT_N_RIGID + 1, s->d.n_modes, FLEXSAT_N_FLEXIBLE);
        else return NULL;
        break;
    case VAR_OUTPUT:
    case VAR_DERIVATIVE:
        snprintf(problem, MESSAGE_SIZE, "%s is computed by the FMU and cannot be set", name);
        break;
    case VAR_CONSTANT:
        snprintf(problem, MESSAGE_SIZE, "%s is a constant built into the generated code of this FMU; rebuild the "
                 "FMU to change it", name);
        break;
    default:
        if (vr == FLEXSAT_VR_N_MODES)
            snprintf(problem, MESSAGE_SIZE, "n_modes = %s: n_modes is an " INTEGER_NAME " parameter, set by "
                     FMI_PREFIX "Set" INTEGER_NAME " to an integer in 0 .. %d (value not taken)",
                     number(value, a, sizeof a), FLEXSAT_N_FLEXIBLE);
        else
            snprintf(problem, MESSAGE_SIZE, VR_NAME "[%u] = %u is not the value reference of a " REAL_NAME
                     " variable", (unsigned)k, vr);
    }
    return problem;
}

/* Take a value check_real accepted. */
static void set_real(Instance *s, unsigned vr, double value) {
    int index, kind = variable_kind(vr, &index);
    if (kind == VAR_INPUT) s->d.u[index] = value;
    else if (kind == VAR_ZETA) s->d.zeta = value;
    else s->d.x[index] = index / 2 >= kept_blocks(&s->d) ? 0.0 : value;   /* a dropped block's: +0 */
}

/* -- FMU state ----------------------------------------------------------------------------- */

static int mode_valid_for(int type, int mode) {
    int common = MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_TERMINATED | MODE_ERROR;
    int own = type == TYPE_ME ? (MODE_EVENT | MODE_CONTINUOUS) : MODE_STEP;
    return (mode & (common | own)) != 0 && (mode & (mode - 1)) == 0;
}

/* NULL if `d` is a consistent state for an instance of `type`, else what is wrong. */
static const char *check_dynamic(const Dynamic *d, int type) {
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

static SavedState *saved_of(void *state) {
    SavedState *p = (SavedState *)state;
    if (!p || p->magic != STATE_MAGIC) return NULL;
    return p;
}

/* the template's memory for FMU states (FMI 2.0: the importer's allocateMemory/freeMemory; FMI 3.0: calloc,
 * free), defined after it includes this header */
static void *allocate_zeroed(Instance *s, size_t size);
static void release(Instance *s, void *p);

/* Store `from` in the FMU state *state: the one given (one of this FMU's), else a new one.  NULL, or what
 * is wrong in problem[MESSAGE_SIZE] (STATE_NAME: the template's name of the FMU-state argument). */
static const char *store_state(Instance *s, void **state, const SavedState *from, char *problem) {
    SavedState *p;
    if (*state) {
        p = saved_of(*state);
        if (!p) {
            snprintf(problem, MESSAGE_SIZE, "*" STATE_NAME " is neither NULL nor an FMU state of this FMU");
            return problem;
        }
    } else {
        p = (SavedState *)allocate_zeroed(s, sizeof(SavedState));
        if (!p) {
            snprintf(problem, MESSAGE_SIZE, "out of memory");
            return problem;
        }
    }
    *p = *from;
    *state = p;
    return NULL;
}

/* Save the instance's evolving data in *state (see store_state). */
static const char *save_state(Instance *s, void **state, char *problem) {
    SavedState now;
    now.magic = STATE_MAGIC;
    now.type = s->type;
    now.d = s->d;
    return store_state(s, state, &now, problem);
}

/* Restore the FMU state `state`, with the layout for its n_modes: NULL, or what is wrong (the instance
 * then unchanged). */
static const char *restore_state(Instance *s, void *state, char *problem) {
    const SavedState *p = saved_of(state);
    const char *invalid;
    if (!p) {
        snprintf(problem, MESSAGE_SIZE, STATE_NAME " is not an FMU state of this FMU (NULL or freed?)");
        return problem;
    }
    if (p->type != s->type) {
        snprintf(problem, MESSAGE_SIZE, "the FMU state was taken from a %s instance; this instance is %s",
                 type_name(p->type), type_name(s->type));
        return problem;
    }
    invalid = check_dynamic(&p->d, s->type);
    if (invalid) {
        snprintf(problem, MESSAGE_SIZE, "invalid FMU state: %s", invalid);
        return problem;
    }
    s->d = p->d;
    use_n_modes(s);
    return NULL;
}

/* Free the FMU state *state (NULL: nothing to do) and set it to NULL: NULL, or what is wrong. */
static const char *free_state(Instance *s, void **state, char *problem) {
    SavedState *p;
    if (!*state) return NULL;
    p = saved_of(*state);
    if (!p) {
        snprintf(problem, MESSAGE_SIZE, "*" STATE_NAME " is not an FMU state of this FMU");
        return problem;
    }
    p->magic = FREED_MAGIC;
    release(s, p);
    *state = NULL;
    return NULL;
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

/* Serialize `p` into out[SERIAL_SIZE]. */
static void serialize_state(const SavedState *p, unsigned char *out) {
    size_t at = 8;
    int k;
    char guid[SERIAL_GUID_SIZE];
    memset(out, 0, SERIAL_SIZE);
    memcpy(out, SERIAL_MAGIC, 8);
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
}

/* Decode the serialized state in[size] into `decoded`: NULL, or what is wrong, written into
 * problem[MESSAGE_SIZE] (the template's message prefixes its function's name).  SERIAL_FMU_NAME and
 * TOKEN_NAME are the template's names of its FMU and of its GUID in these messages. */
static const char *deserialize_state(const unsigned char *in, size_t size, SavedState *decoded, char *problem) {
    size_t at = 8;
    uint32_t version, order, total, states, type, modes;
    char guid[SERIAL_GUID_SIZE];
    const char *invalid;
    int k;
    if (size < SERIAL_HEADER_SIZE || memcmp(in, SERIAL_MAGIC, 8) != 0) {
        snprintf(problem, MESSAGE_SIZE, "not a serialized state of a " SERIAL_FMU_NAME " (%u bytes, no header)",
                 (unsigned)size);
        return problem;
    }
    version = get_u32(in, &at);
    order = get_u32(in, &at);
    total = get_u32(in, &at);
    states = get_u32(in, &at);
    type = get_u32(in, &at);
    memset(decoded, 0, sizeof *decoded);
    decoded->d.mode = (int)get_u32(in, &at);  /* checked by check_dynamic */
    modes = get_u32(in, &at);
    decoded->d.n_modes = modes <= (uint32_t)FLEXSAT_N_FLEXIBLE ? (int)modes : -1;  /* -1: refused there */
    memcpy(guid, in + at, SERIAL_GUID_SIZE);
    guid[SERIAL_GUID_SIZE - 1] = '\0';
    at += SERIAL_GUID_SIZE;
    if (version != SERIAL_VERSION)
        snprintf(problem, MESSAGE_SIZE, "serialization version %u, this FMU reads version %u", (unsigned)version,
                 SERIAL_VERSION);
    else if (order != SERIAL_BYTE_ORDER)
        snprintf(problem, MESSAGE_SIZE, "the state was serialized with another byte order");
    else if (strcmp(guid, FLEXSAT_GUID) != 0)
        snprintf(problem, MESSAGE_SIZE, "the state belongs to another FMU (" TOKEN_NAME " \"%s\", this FMU \"%s\")",
                 guid, FLEXSAT_GUID);
    else if (total != SERIAL_SIZE || size != SERIAL_SIZE || states != (unsigned)NX)
        snprintf(problem, MESSAGE_SIZE, "size = %u bytes (header: %u bytes, %u states); this FMU expects %u "
                 "bytes, %u states", (unsigned)size, (unsigned)total, (unsigned)states, (unsigned)SERIAL_SIZE,
                 (unsigned)NX);
    else if (type != TYPE_ME && type != TYPE_CS)
        snprintf(problem, MESSAGE_SIZE, "invalid interface type %u", (unsigned)type);
    else {
        decoded->magic = STATE_MAGIC;
        decoded->type = (int)type;
        decoded->d.time = get_double(in, &at);
        decoded->d.zeta = get_double(in, &at);
        for (k = 0; k < NU; k++) decoded->d.u[k] = get_double(in, &at);
        for (k = 0; k < NX; k++) decoded->d.x[k] = get_double(in, &at);
        invalid = check_dynamic(&decoded->d, decoded->type);
        if (!invalid) return NULL;
        snprintf(problem, MESSAGE_SIZE, "invalid FMU state: %s", invalid);
    }
    return problem;
}
