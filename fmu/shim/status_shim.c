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
 * Arguments: pythonfmu dereferences every pointer it is given and passes FMU
 * states to Python unchecked, so a NULL array, a NULL or foreign FMU state
 * or a NULL size pointer crashes the importer or ends in fmi2Fatal.  The
 * shim refuses what it can check before the call reaches pythonfmu, with
 * fmi2Error and a message naming the function and the argument: the
 * component (NULL or not one of this library's instances), NULL arrays with
 * nvr > 0, NULL strings in fmi2SetString, NULL output pointers, fmuType
 * other than fmi2CoSimulation, and every FMU state that is not one this
 * instance handed out and has not freed (each instance keeps a list of
 * them; fmi2FreeInstance frees the ones left).  fmi2SerializeFMUstate
 * checks `size` against the state's size (pythonfmu copies `size` bytes
 * out of a shorter buffer), and fmi2DeSerializeFMUstate accepts only bytes
 * that this FMU's serialization reproduces exactly (the slaves' encoding is
 * canonical): garbage bytes are refused there, not at a later
 * fmi2SetFMUstate.
 *
 * fmi2Fatal: pythonfmu returns it for any Python exception that reaches it,
 * after it has released its Python objects without clearing its pointers
 * (handle_py_exception -> cleanPyObject): the next call on that instance
 * uses freed objects, and its fmi2FreeInstance releases them a second
 * time; either crashes the process.  The fatal status concerns that one
 * instance only (the interpreter and the other instances are intact), so
 * the shim returns fmi2Error for it -- FMI 2.0's status for an instance
 * that can only be freed -- logs why, and from then on answers every call
 * on that instance except fmi2FreeInstance with fmi2Error and a message,
 * without touching the inner instance.  fmi2FreeInstance then frees only
 * the shim's own data.  The inner instance (a few hundred bytes of C++
 * objects, and the FMU states it still holds) is deliberately leaked:
 * freeing it would release its Python objects twice, and a leak is better
 * than a crash.  Messages of status fmi2Fatal are forwarded with status
 * fmi2Error, the status the call returns.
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
 *
 * Python runtime: pythonfmu's binary does not link libpython; it expects the
 * importer's process to provide the Python C API (fmpy's Python does).  In
 * a process without it (a C importer) dlopen of the inner binary fails with
 * "undefined symbol: _Py_NoneStruct".  So before the first load of the inner
 * binary, if no Py_IsInitialized is visible in the process, the shim starts
 * the Python the FMU was built with, as recorded by fmu/build.py in
 * resources/flexsat_python_runtime.txt (found through fmi2Instantiate's
 * fmuResourceLocation): it checks the recorded libpython, standard library
 * (its os.py) and path entries (the venv's site-packages: numpy, scipy,
 * control) before loading anything -- Py_Initialize aborts the process when
 * it cannot find its standard library, and a libpython once loaded would
 * hide a later fix from this check --, dlopens libpython with RTLD_GLOBAL
 * (the inner binary's undefined symbols then resolve to it), and calls
 * Py_InitializeEx(0) with PYTHONHOME and PYTHONPATH set to the recorded
 * values for that call only (the importer's environment, which its child
 * processes inherit, is restored at once; 0: the importer keeps its signal
 * handlers).  It then releases the GIL, as pythonfmu's own initialization
 * does, since pythonfmu takes it with PyGILState_Ensure in every call.
 * pythonfmu finds the interpreter initialized and leaves it alone; nobody
 * finalizes it: Py_Finalize at exit runs scipy's module teardown
 * (scipy._lib._uarray's globals_free), which reads memory it has freed and
 * crashed about one exit in five when pythonfmu finalized an interpreter in
 * a C host; the process's exit releases everything anyway.  Where the
 * runtime cannot be started, fmi2Instantiate returns NULL and logs what is
 * missing and what to install or rebuild.  A process that already has the
 * Python C API (fmpy) takes none of this path.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fmi2Functions.h"

#ifndef INNER_LIBRARY
#error "compile with -DINNER_LIBRARY=\"<file name of the pythonfmu binary>\""
#endif

#define SHIM_MAGIC 0x5346534du          /* "MSFS": a live instance of this library */
#define MESSAGE_SIZE 1024

/* ---------------------------------------------------------------- inner binary */

static pthread_mutex_t load_lock = PTHREAD_MUTEX_INITIALIZER;
static void *inner_handle = NULL;
static void *self_handle = NULL;
static void (*inner_finalize)(void) = NULL;    /* pythonfmu's finalizePythonInterpreter */
static char model_identifier[256] = "this FMU";  /* the file name of this library, without extension */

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

static void set_model_identifier(const char *library)
{
    const char *slash = strrchr(library, '/');
    const char *base = slash ? slash + 1 : library;
    size_t n = strcspn(base, ".");
    if (n == 0 || n >= sizeof model_identifier) return;
    memcpy(model_identifier, base, n);
    model_identifier[n] = '\0';
}

/* ---------------------------------------------------------------- Python runtime (see the header) */

#define RUNTIME_RECORD "flexsat_python_runtime.txt"    /* written by fmu/build.py (`python_runtime_record`) */
#define RUNTIME_FORMAT "flexsat-python-runtime 1"
#define RUNTIME_PATH_SIZE 4096
#define REBUILD "or rebuild the FMU with `python -m fmu build` on this machine"

static struct {
    char version[32];
    char library[RUNTIME_PATH_SIZE];
    char home[RUNTIME_PATH_SIZE];
    char stdlib[RUNTIME_PATH_SIZE];
    char pythonpath[4 * RUNTIME_PATH_SIZE];     /* the recorded path entries, ':'-separated (PYTHONPATH) */
} runtime;                                      /* under load_lock */

static const char *fail(char *message, size_t size, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vsnprintf(message, size, format, args);
    va_end(args);
    return message;
}

static int is_file(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static int is_folder(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

static int hex_digit(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* The local path of fmuResourceLocation (a file URI, percent-decoded, or a plain path, as pythonfmu also
 * accepts), without trailing '/'; 0 if it is empty, names another host, or does not fit `size`. */
static int resources_folder(const char *location, char *out, size_t size)
{
    const char *p = location;
    size_t n = 0;
    if (strncmp(p, "file://", 7) == 0) {
        p += 7;
        if (strncmp(p, "localhost/", 10) == 0) p += 9;
        if (*p != '/') return 0;
    } else if (strncmp(p, "file:/", 6) == 0) {
        p += 5;
    }
    for (; *p; p++) {
        char c = *p;
        if (c == '%') {
            int high = hex_digit(p[1]), low = high < 0 ? -1 : hex_digit(p[2]);
            if (low < 0 || (high == 0 && low == 0)) return 0;
            c = (char)(16 * high + low);
            p += 2;
        }
        if (n + 1 >= size) return 0;
        out[n++] = c;
    }
    while (n > 1 && out[n - 1] == '/') n--;
    out[n] = '\0';
    return n > 0;
}

static int copy_value(char *target, size_t size, const char *value)
{
    if (strlen(value) >= size) return 0;
    strcpy(target, value);
    return 1;
}

/* Read the runtime record `record` into `runtime`; NULL on success, else a message. */
static const char *read_runtime_locked(const char *record, char *message, size_t size)
{
    char line[RUNTIME_PATH_SIZE + 16];
    int number = 0, format_seen = 0;
    size_t used = 0;
    const char *problem = NULL;
    FILE *file = fopen(record, "r");

    memset(&runtime, 0, sizeof runtime);
    if (file == NULL)
        return fail(message, size, "status shim: this process has no Python runtime, and %s, the record of the "
                    "Python this FMU was built with, cannot be read (%s): " REBUILD, record, strerror(errno));
    while (problem == NULL && fgets(line, sizeof line, file) != NULL) {
        size_t n = strlen(line);
        char *value;
        number++;
        if (n > 0 && line[n - 1] == '\n') line[--n] = '\0';
        else if (!feof(file)) { problem = "line too long"; break; }
        if (line[0] == '#' || line[0] == '\0') continue;
        value = strchr(line, ' ');
        if (value == NULL) { problem = "expected 'key value'"; break; }
        *value++ = '\0';
        if (!format_seen) {
            if (strcmp(line, "format") != 0 || strcmp(value, RUNTIME_FORMAT) != 0)
                problem = "the first line must be 'format " RUNTIME_FORMAT "'";
            format_seen = 1;
        } else if (strcmp(line, "version") == 0) {
            if (!copy_value(runtime.version, sizeof runtime.version, value)) problem = "version too long";
        } else if (strcmp(line, "library") == 0) {
            if (!copy_value(runtime.library, sizeof runtime.library, value)) problem = "library path too long";
        } else if (strcmp(line, "home") == 0) {
            if (!copy_value(runtime.home, sizeof runtime.home, value)) problem = "home path too long";
        } else if (strcmp(line, "stdlib") == 0) {
            if (!copy_value(runtime.stdlib, sizeof runtime.stdlib, value)) problem = "stdlib path too long";
        } else if (strcmp(line, "path") == 0) {
            size_t length = strlen(value);
            if (length == 0 || strchr(value, ':') != NULL) problem = "a path entry is empty or holds ':' "
                                                                      "(PYTHONPATH cannot carry it)";
            else if (length >= RUNTIME_PATH_SIZE || used + length + 2 > sizeof runtime.pythonpath)
                problem = "path entries too long";
            else {
                if (used > 0) runtime.pythonpath[used++] = ':';
                memcpy(runtime.pythonpath + used, value, length + 1);
                used += length;
            }
        } else {
            problem = "unknown key";
        }
    }
    if (problem == NULL && ferror(file)) problem = "read error";
    fclose(file);
    if (problem == NULL && !format_seen) problem = "empty";
    if (problem == NULL && (runtime.version[0] == '\0' || runtime.home[0] == '\0' || runtime.stdlib[0] == '\0'))
        problem = "version, home or stdlib missing";
    if (problem != NULL)
        return fail(message, size, "status shim: this process has no Python runtime, and %s, the record of the "
                    "Python this FMU was built with, is not valid (line %d: %s): " REBUILD, record, number, problem);
    return NULL;
}

/* The Python C API functions the shim calls (it links no libpython: looked up in the loaded one). */
typedef int python_is_initialized(void);
typedef void python_initialize_ex(int);
typedef void *python_save_thread(void);

/* Restore the environment variable `name` to `old` (NULL: unset) and free `old`. */
static void restore_variable(const char *name, char *old)
{
    if (old != NULL) setenv(name, old, 1);
    else unsetenv(name);
    free(old);
}

static char *saved_variable(const char *name)
{
    const char *value = getenv(name);
    return value ? strdup(value) : NULL;
}

/* Start the recorded Python runtime unless the process has the Python C API already (under load_lock). */
static const char *start_python_locked(const char *location, char *message, size_t size)
{
    char folder[RUNTIME_PATH_SIZE], record[RUNTIME_PATH_SIZE + 64], landmark[RUNTIME_PATH_SIZE + 16];
    python_is_initialized *is_initialized;
    python_initialize_ex *initialize;
    python_save_thread *save_thread;
    const char *failure, *name, *slash;
    char *old_home, *old_path;
    void *handle;

    if (dlsym(RTLD_DEFAULT, "Py_IsInitialized") != NULL) return NULL;
    if (location == NULL || !resources_folder(location, folder, sizeof folder))
        return fail(message, size, "status shim: this process has no Python runtime, and fmuResourceLocation = "
                    "\"%s\" is not a local file URI, so the record of the FMU's Python (resources/" RUNTIME_RECORD
                    ") cannot be found: pass the URI of the extracted FMU's resources folder",
                    location ? location : "(NULL)");
    snprintf(record, sizeof record, "%s/" RUNTIME_RECORD, folder);
    failure = read_runtime_locked(record, message, size);
    if (failure != NULL) return failure;
    slash = strrchr(runtime.library, '/');
    name = slash ? slash + 1 : "libpython";
    if (runtime.library[0] == '\0')
        return fail(message, size, "status shim: this process has no Python runtime, and the Python %s this FMU "
                    "was built with has no shared libpython (%s): a host without Python needs one: rebuild the FMU "
                    "with a Python %s built with --enable-shared, or run it from a Python importer (fmpy)",
                    runtime.version, record, runtime.version);
    if (!is_file(runtime.library))
        return fail(message, size, "status shim: this process has no Python runtime, and %s not found at %s "
                    "(recorded in %s): install Python %s with a shared libpython there, " REBUILD, name,
                    runtime.library, record, runtime.version);
    snprintf(landmark, sizeof landmark, "%s/os.py", runtime.stdlib);
    if (!is_file(landmark))
        return fail(message, size, "status shim: the standard library of the Python %s this FMU was built with "
                    "is missing: no %s (recorded in %s): install Python %s there (PYTHONHOME %s), " REBUILD,
                    runtime.version, landmark, record, runtime.version, runtime.home);
    for (const char *entry = runtime.pythonpath; *entry; ) {
        size_t length = strcspn(entry, ":");
        char path[RUNTIME_PATH_SIZE];
        memcpy(path, entry, length);
        path[length] = '\0';
        if (!is_folder(path))
            return fail(message, size, "status shim: the Python path entry %s recorded in %s is not a folder: it "
                        "held the packages the FMU imports (numpy, scipy, control): recreate it (pip install "
                        "numpy scipy control into that environment), " REBUILD, path, record);
        entry += length + (entry[length] == ':');
    }
    handle = dlopen(runtime.library, RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE);
    if (handle == NULL)
        return fail(message, size, "status shim: this process has no Python runtime, and %s (recorded in %s) "
                    "cannot be loaded: %s: install Python %s with a shared libpython there, " REBUILD,
                    runtime.library, record, dlerror(), runtime.version);
    *(void **)(&is_initialized) = dlsym(handle, "Py_IsInitialized");
    *(void **)(&initialize) = dlsym(handle, "Py_InitializeEx");
    *(void **)(&save_thread) = dlsym(handle, "PyEval_SaveThread");
    if (is_initialized == NULL || initialize == NULL || save_thread == NULL)
        return fail(message, size, "status shim: %s (recorded in %s) is not a Python runtime: it lacks "
                    "Py_InitializeEx or PyEval_SaveThread: install Python %s with a shared libpython there, "
                    REBUILD, runtime.library, record, runtime.version);
    if (is_initialized()) return NULL;
    old_home = saved_variable("PYTHONHOME");
    old_path = saved_variable("PYTHONPATH");
    setenv("PYTHONHOME", runtime.home, 1);
    if (runtime.pythonpath[0] != '\0') setenv("PYTHONPATH", runtime.pythonpath, 1);
    else unsetenv("PYTHONPATH");
    initialize(0);
    restore_variable("PYTHONHOME", old_home);
    restore_variable("PYTHONPATH", old_path);
    (void)save_thread();            /* the main thread state is never restored: the interpreter is never finalized */
    return NULL;
}

/* ---------------------------------------------------------------- loading the inner binary */

/* Load the inner binary from this library's own folder, after starting the Python runtime it needs if the
 * process has none; NULL on success, else a message (under load_lock). */
static const char *load_inner_locked(const char *location, char *message, size_t size)
{
    Dl_info info;
    char path[4096];
    const char *slash, *failure;
    size_t folder;

    if (inner_handle != NULL) return NULL;
    failure = start_python_locked(location, message, size);
    if (failure != NULL) return failure;
    /* an object of this library, not a function: ISO C has no function-to-object pointer conversion */
    if (dladdr((const void *)model_identifier, &info) == 0 || info.dli_fname == NULL) {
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
    set_model_identifier(info.dli_fname);
    if (self_handle == NULL) self_handle = dlopen(info.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
    void *handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (handle == NULL) {
        snprintf(message, size, "status shim: cannot load %s: %s", path, dlerror());
        return message;
    }
#define RESOLVE(name) \
    *(void **)(&inner.name) = dlsym(handle, #name); \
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

static const char *load_inner(const char *location, char *message, size_t size)
{
    const char *failure;
    pthread_mutex_lock(&load_lock);
    failure = load_inner_locked(location, message, size);
    pthread_mutex_unlock(&load_lock);
    return failure;
}

/* ---------------------------------------------------------------- instances */

typedef struct {
    unsigned magic;                         /* SHIM_MAGIC while the instance lives */
    fmi2Component inner;
    char *name;                             /* instanceName, for the shim's own messages */
    fmi2CallbackFunctions callbacks;        /* given to the inner binary: logger = shim_logger */
    fmi2CallbackLogger user_logger;
    fmi2ComponentEnvironment user_environment;
    fmi2Boolean logging_on;
    size_t n_categories;
    char **categories;
    fmi2Status logged;                      /* worst status logged during the current call */
    const char *broken_by;                  /* the call that got fmi2Fatal from the inner binary, or NULL */
    fmi2FMUstate *states;                   /* FMU states handed out by this instance and not freed */
    size_t n_states, states_capacity;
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
    if (status == fmi2Fatal) status = fmi2Error;        /* see the header: fatal concerns this instance */
    if (status > s->logged && status <= fmi2Error) s->logged = status;
    if (status >= fmi2Error || (s->logging_on && category_enabled(s, category)))
        forward_message(s, instanceName, status, category, message);
}

/* Log the shim's own message (status fmi2Error) for instance `s` and return fmi2Error. */
static fmi2Status refuse(Shim *s, const char *format, ...)
{
    char text[MESSAGE_SIZE];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    forward_message(s, s->name, fmi2Error, "logStatusError", text);
    return fmi2Error;
}

/* The status of a call: the worst of the inner status and the logged ones; fmi2Fatal breaks the instance. */
static fmi2Status finish(Shim *s, const char *function, fmi2Status status)
{
    if (status == fmi2Fatal) {
        s->broken_by = function;
        return refuse(s, "%s: pythonfmu reported fmi2Fatal: it has released this instance's Python objects, "
                      "so the instance cannot be used again; every further call on it except "
                      "fmi2FreeInstance returns fmi2Error (other instances are not affected)", function);
    }
    if (status >= fmi2Pending) return status;
    return s->logged > status ? s->logged : status;
}

/* The instance behind `c`, or NULL (a NULL or foreign pointer: nothing can be logged). */
static Shim *shim_of(fmi2Component c)
{
    Shim *s = (Shim *)c;
    if (s == NULL || s->magic != SHIM_MAGIC) return NULL;
    return s;
}

#define SHIM(c, function) \
    Shim *s = shim_of(c); \
    if (s == NULL) return fmi2Error; \
    s->logged = fmi2OK; \
    if (s->broken_by != NULL) \
        return refuse(s, "%s: refused: the instance is unusable since pythonfmu reported fmi2Fatal in %s; " \
                      "only fmi2FreeInstance is possible", function, s->broken_by);
#define FORWARD(function, call) return finish(s, function, inner.call)

/* Refuse NULL arrays of an nvr-sized call (pythonfmu reads and writes them unchecked). */
#define ARRAYS(function, vr, nvr, value) \
    if ((nvr) > (size_t)INT_MAX) \
        return refuse(s, "%s: nvr = %zu is too large: accepted range is 0 .. %d", function, (size_t)(nvr), INT_MAX); \
    if ((nvr) > 0 && (vr) == NULL) return refuse(s, "%s: vr[] is NULL, but nvr = %zu", function, (size_t)(nvr)); \
    if ((nvr) > 0 && (value) == NULL) \
        return refuse(s, "%s: value[] is NULL, but nvr = %zu", function, (size_t)(nvr));

#define NOT_NULL(function, pointer, what) \
    if ((pointer) == NULL) return refuse(s, "%s: %s must not be NULL", function, what);

/* -- the FMU states an instance handed out --------------------------------------------------- */

static int state_known(const Shim *s, fmi2FMUstate state)
{
    if (state == NULL) return 0;
    for (size_t i = 0; i < s->n_states; i++)
        if (s->states[i] == state) return 1;
    return 0;
}

/* Room for one more state; 0 when out of memory. */
static int reserve_state(Shim *s)
{
    if (s->n_states < s->states_capacity) return 1;
    size_t capacity = s->states_capacity ? 2 * s->states_capacity : 8;
    fmi2FMUstate *grown = (fmi2FMUstate *)realloc(s->states, capacity * sizeof *grown);
    if (grown == NULL) return 0;
    s->states = grown;
    s->states_capacity = capacity;
    return 1;
}

static void add_state(Shim *s, fmi2FMUstate state)      /* after reserve_state */
{
    s->states[s->n_states++] = state;
}

/* Free a known state in the inner binary and forget it. */
static void free_state(Shim *s, fmi2FMUstate state)
{
    for (size_t i = 0; i < s->n_states; i++) {
        if (s->states[i] == state) {
            s->states[i] = s->states[--s->n_states];
            inner.fmi2FreeFMUstate(s->inner, &state);
            return;
        }
    }
}

static fmi2Status refuse_state(Shim *s, const char *function, const char *argument, fmi2FMUstate state)
{
    if (state == NULL) return refuse(s, "%s: %s is NULL: it must be an FMU state of this instance", function,
                                     argument);
    return refuse(s, "%s: %s = %p is not an FMU state of this instance (freed, never taken, or taken by "
                  "another instance): accepted are the states its fmi2GetFMUstate and "
                  "fmi2DeSerializeFMUstate returned and fmi2FreeFMUstate has not freed", function, argument, state);
}

/* ---------------------------------------------------------------- FMI 2.0 API */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

/* Log a failure of fmi2Instantiate (no instance yet) to the importer's logger, '%' doubled. */
static void instantiate_error(const fmi2CallbackFunctions *functions, fmi2String instanceName,
                              const char *format, ...)
{
    char text[4 * MESSAGE_SIZE], escaped[8 * MESSAGE_SIZE];     /* room for the runtime messages' paths */
    size_t n = 0;
    va_list args;
    if (functions == NULL || functions->logger == NULL) return;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    for (const char *p = text; *p; p++) {
        escaped[n++] = *p;
        if (*p == '%') escaped[n++] = '%';
    }
    escaped[n] = '\0';
    functions->logger(functions->componentEnvironment, instanceName ? instanceName : "", fmi2Error,
                      "logStatusError", escaped);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    char message[4600];
    const char *failure = load_inner(fmuResourceLocation, message, sizeof message);
    Shim *s;

    if (failure != NULL) {
        instantiate_error(functions, instanceName, "%s", failure);
        return NULL;
    }
    if (instanceName == NULL || instanceName[0] == '\0') {
        instantiate_error(functions, instanceName, "fmi2Instantiate: instanceName must be a non-empty string");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        instantiate_error(functions, instanceName, "fmi2Instantiate: fmuType = %d: %s implements "
                          "Co-Simulation only (fmi2CoSimulation = %d)", (int)fmuType, model_identifier,
                          (int)fmi2CoSimulation);
        return NULL;
    }
    if (fmuGUID == NULL || fmuResourceLocation == NULL) {
        instantiate_error(functions, instanceName, "fmi2Instantiate: %s must not be NULL",
                          fmuGUID == NULL ? "fmuGUID" : "fmuResourceLocation");
        return NULL;
    }
    s = (Shim *)calloc(1, sizeof(Shim));
    if (s == NULL) return NULL;
    s->name = strdup(instanceName);
    if (s->name == NULL) {
        free(s);
        return NULL;
    }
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
        free(s->name);
        free(s);
        return NULL;
    }
    s->magic = SHIM_MAGIC;
    return (fmi2Component)s;
}

void fmi2FreeInstance(fmi2Component c)
{
    Shim *s = shim_of(c);
    if (s == NULL) return;
    if (s->broken_by == NULL) {
        while (s->n_states > 0) free_state(s, s->states[s->n_states - 1]);
        inner.fmi2FreeInstance(s->inner);
    }
    /* else: the inner instance and its states are leaked on purpose (see the header) */
    s->magic = 0;
    free(s->states);
    free_categories(s);
    free(s->name);
    free(s);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    SHIM(c, "fmi2SetDebugLogging")
    if (nCategories > 0 && categories == NULL)
        return refuse(s, "fmi2SetDebugLogging: categories[] is NULL, but nCategories = %zu", nCategories);
    for (size_t i = 0; i < nCategories; i++)
        if (categories[i] == NULL) return refuse(s, "fmi2SetDebugLogging: categories[%zu] is NULL", i);
    free_categories(s);
    s->logging_on = loggingOn;
    if (nCategories > 0) {
        s->categories = (char **)calloc(nCategories, sizeof(char *));
        if (s->categories == NULL) return refuse(s, "fmi2SetDebugLogging: out of memory");
        for (size_t i = 0; i < nCategories; i++) {
            s->categories[i] = strdup(categories[i]);
            if (s->categories[i] == NULL) return refuse(s, "fmi2SetDebugLogging: out of memory");
            s->n_categories = i + 1;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    SHIM(c, "fmi2SetupExperiment")
    FORWARD("fmi2SetupExperiment",
            fmi2SetupExperiment(s->inner, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{ SHIM(c, "fmi2EnterInitializationMode") FORWARD("fmi2EnterInitializationMode", fmi2EnterInitializationMode(s->inner)); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{ SHIM(c, "fmi2ExitInitializationMode") FORWARD("fmi2ExitInitializationMode", fmi2ExitInitializationMode(s->inner)); }
fmi2Status fmi2Terminate(fmi2Component c) { SHIM(c, "fmi2Terminate") FORWARD("fmi2Terminate", fmi2Terminate(s->inner)); }
fmi2Status fmi2Reset(fmi2Component c) { SHIM(c, "fmi2Reset") FORWARD("fmi2Reset", fmi2Reset(s->inner)); }

#define GET_SET(function, type) \
fmi2Status function(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, type value[]) \
{ \
    SHIM(c, #function) \
    ARRAYS(#function, vr, nvr, value) \
    FORWARD(#function, function(s->inner, vr, nvr, value)); \
}
GET_SET(fmi2GetReal, fmi2Real)
GET_SET(fmi2GetInteger, fmi2Integer)
GET_SET(fmi2GetBoolean, fmi2Boolean)
GET_SET(fmi2GetString, fmi2String)
GET_SET(fmi2SetReal, const fmi2Real)
GET_SET(fmi2SetInteger, const fmi2Integer)
GET_SET(fmi2SetBoolean, const fmi2Boolean)
#undef GET_SET

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    SHIM(c, "fmi2SetString")
    ARRAYS("fmi2SetString", vr, nvr, value)
    for (size_t i = 0; i < nvr; i++)
        if (value[i] == NULL) return refuse(s, "fmi2SetString: value[%zu] is NULL (vr[%zu] = %u)", i, i, vr[i]);
    FORWARD("fmi2SetString", fmi2SetString(s->inner, vr, nvr, value));
}

/* -- FMU states ------------------------------------------------------------------------------ */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    fmi2FMUstate taken = NULL, old;
    fmi2Status status;
    SHIM(c, "fmi2GetFMUstate")
    NOT_NULL("fmi2GetFMUstate", FMUstate, "FMUstate (where the state is stored)")
    old = *FMUstate;
    if (old != NULL && !state_known(s, old))
        return refuse(s, "fmi2GetFMUstate: *FMUstate = %p is neither NULL (a new state) nor an FMU state of "
                      "this instance (reused)", old);
    if (!reserve_state(s)) return refuse(s, "fmi2GetFMUstate: out of memory");
    status = finish(s, "fmi2GetFMUstate", inner.fmi2GetFMUstate(s->inner, &taken));
    if (s->broken_by != NULL) return status;
    if (status >= fmi2Error || taken == NULL) {
        if (taken != NULL) inner.fmi2FreeFMUstate(s->inner, &taken);
        return status >= fmi2Error ? status : refuse(s, "fmi2GetFMUstate: the FMU returned no state");
    }
    add_state(s, taken);
    if (old != NULL) free_state(s, old);
    *FMUstate = taken;
    return status;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    SHIM(c, "fmi2SetFMUstate")
    if (!state_known(s, FMUstate)) return refuse_state(s, "fmi2SetFMUstate", "FMUstate", FMUstate);
    FORWARD("fmi2SetFMUstate", fmi2SetFMUstate(s->inner, FMUstate));
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    SHIM(c, "fmi2FreeFMUstate")
    NOT_NULL("fmi2FreeFMUstate", FMUstate, "FMUstate (the address of the state to free)")
    if (*FMUstate == NULL) return fmi2OK;                   /* FMI 2.0: a NULL state is ignored */
    if (!state_known(s, *FMUstate)) return refuse_state(s, "fmi2FreeFMUstate", "*FMUstate", *FMUstate);
    free_state(s, *FMUstate);
    *FMUstate = NULL;
    return finish(s, "fmi2FreeFMUstate", fmi2OK);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    SHIM(c, "fmi2SerializedFMUstateSize")
    if (!state_known(s, FMUstate)) return refuse_state(s, "fmi2SerializedFMUstateSize", "FMUstate", FMUstate);
    NOT_NULL("fmi2SerializedFMUstateSize", size, "size (where the size is stored)")
    FORWARD("fmi2SerializedFMUstateSize", fmi2SerializedFMUstateSize(s->inner, FMUstate, size));
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    size_t needed = 0;
    fmi2Status status;
    SHIM(c, "fmi2SerializeFMUstate")
    if (!state_known(s, FMUstate)) return refuse_state(s, "fmi2SerializeFMUstate", "FMUstate", FMUstate);
    NOT_NULL("fmi2SerializeFMUstate", serializedState, "serializedState[]")
    status = finish(s, "fmi2SerializeFMUstate", inner.fmi2SerializedFMUstateSize(s->inner, FMUstate, &needed));
    if (status >= fmi2Error) return status;
    if (size < needed)
        return refuse(s, "fmi2SerializeFMUstate: size = %zu bytes, but the serialized state has %zu bytes "
                      "(fmi2SerializedFMUstateSize): accepted range is size >= %zu", size, needed, needed);
    FORWARD("fmi2SerializeFMUstate", fmi2SerializeFMUstate(s->inner, FMUstate, serializedState, needed));
}

/* 1 if serializing `state` gives exactly the `size` bytes `data`; 0 if not; -1 if that failed (logged). */
static int reproduces(Shim *s, fmi2FMUstate state, const fmi2Byte *data, size_t size)
{
    size_t n = 0;
    fmi2Byte *copy;
    int same;
    if (finish(s, "fmi2DeSerializeFMUstate", inner.fmi2SerializedFMUstateSize(s->inner, state, &n)) >= fmi2Error)
        return -1;
    if (n != size) return 0;
    copy = (fmi2Byte *)malloc(n ? n : 1);
    if (copy == NULL) return -1;
    if (finish(s, "fmi2DeSerializeFMUstate", inner.fmi2SerializeFMUstate(s->inner, state, copy, n)) >= fmi2Error) {
        free(copy);
        return -1;
    }
    same = memcmp(copy, data, n) == 0;
    free(copy);
    return same;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    fmi2FMUstate decoded = NULL, old;
    fmi2Status status;
    int valid;
    SHIM(c, "fmi2DeSerializeFMUstate")
    NOT_NULL("fmi2DeSerializeFMUstate", serializedState, "serializedState[]")
    NOT_NULL("fmi2DeSerializeFMUstate", FMUstate, "FMUstate (where the state is stored)")
    if (size == 0) return refuse(s, "fmi2DeSerializeFMUstate: size = 0: a serialized state is never empty");
    old = *FMUstate;
    if (old != NULL && !state_known(s, old))
        return refuse(s, "fmi2DeSerializeFMUstate: *FMUstate = %p is neither NULL (a new state) nor an FMU "
                      "state of this instance (reused)", old);
    if (!reserve_state(s)) return refuse(s, "fmi2DeSerializeFMUstate: out of memory");
    status = finish(s, "fmi2DeSerializeFMUstate",
                    inner.fmi2DeSerializeFMUstate(s->inner, serializedState, size, &decoded));
    if (s->broken_by != NULL) return status;
    if (status >= fmi2Error || decoded == NULL) {
        if (decoded != NULL) inner.fmi2FreeFMUstate(s->inner, &decoded);
        return status >= fmi2Error ? status : refuse(s, "fmi2DeSerializeFMUstate: the FMU returned no state");
    }
    valid = reproduces(s, decoded, serializedState, size);
    if (s->broken_by != NULL) return fmi2Error;
    if (valid != 1) {
        inner.fmi2FreeFMUstate(s->inner, &decoded);
        if (valid < 0) return refuse(s, "fmi2DeSerializeFMUstate: the decoded state cannot be checked");
        return refuse(s, "fmi2DeSerializeFMUstate: the %zu bytes of serializedState are not an FMU state "
                      "serialized by %s: accepted are exactly the bytes fmi2SerializeFMUstate of this FMU "
                      "wrote", size, model_identifier);
    }
    add_state(s, decoded);
    if (old != NULL) free_state(s, old);
    *FMUstate = decoded;
    return status;
}

/* -- the rest ---------------------------------------------------------------------------------- */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    SHIM(c, "fmi2GetDirectionalDerivative")
    FORWARD("fmi2GetDirectionalDerivative",
            fmi2GetDirectionalDerivative(s->inner, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown));
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    SHIM(c, "fmi2SetRealInputDerivatives")
    FORWARD("fmi2SetRealInputDerivatives", fmi2SetRealInputDerivatives(s->inner, vr, nvr, order, value));
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    SHIM(c, "fmi2GetRealOutputDerivatives")
    FORWARD("fmi2GetRealOutputDerivatives", fmi2GetRealOutputDerivatives(s->inner, vr, nvr, order, value));
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    SHIM(c, "fmi2DoStep")
    FORWARD("fmi2DoStep",
            fmi2DoStep(s->inner, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint));
}
fmi2Status fmi2CancelStep(fmi2Component c) { SHIM(c, "fmi2CancelStep") FORWARD("fmi2CancelStep", fmi2CancelStep(s->inner)); }

#define STATUS(function, type) \
fmi2Status function(fmi2Component c, const fmi2StatusKind k, type *value) \
{ \
    SHIM(c, #function) \
    NOT_NULL(#function, value, "value (where the status is stored)") \
    FORWARD(#function, function(s->inner, k, value)); \
}
STATUS(fmi2GetStatus, fmi2Status)
STATUS(fmi2GetRealStatus, fmi2Real)
STATUS(fmi2GetIntegerStatus, fmi2Integer)
STATUS(fmi2GetBooleanStatus, fmi2Boolean)
STATUS(fmi2GetStringStatus, fmi2String)
#undef STATUS
