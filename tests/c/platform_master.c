/* A portable FMI 2.0 and FMI 3.0 co-simulation master in C, built for every platform the
 * FMUs carry (Linux, and Windows under wine, aarch64 under qemu) so that each binary runs
 * the same scenarios:
 *   platform_master 2|3 LIBRARY GUID < SCRIPT
 * It loads LIBRARY as a master does (dlopen or LoadLibrary, functions by name) and runs a
 * script read from stdin, one command a line (fmpy_tests/test_platforms.py writes them
 * from the model description, so value references are never typed here):
 *   new NAME                      instantiate (co-simulation; warnings and errors logged)
 *   new_events NAME               FMI 3.0: instantiate with event mode and early return
 *   real VR VALUE | enum VR VALUE | bool VR 0|1   set one value (fmi2SetReal/Integer/Boolean,
 *                                 fmi3SetFloat64/Int64/Boolean)
 *   init                          setup, enter and exit initialization mode, start time 0
 *   step H N                      N steps of H from the instance's time
 *   events H N                    FMI 3.0, event mode: N steps of H, each returning early at
 *                                 every event (printed as "real 0 TIME"), event mode handled
 *   get VR...  | int VR... | string VR    print values (Real/Float64 with %.17g)
 *   save | serialize | deserialize | restore | truncated | reset | free
 *                                 FMU state: take one, serialize it (prints the size),
 *                                 deserialize the blob, set the deserialized state, a
 *                                 truncated blob (must be refused), reset, free the instance
 *   clock                         print a monotonic clock in seconds (benches/platforms.py)
 *   # ...                         printed as is (a scenario's title)
 * Every call's status is printed ("status CALL CODE") and every logged message
 * ("log CODE CATEGORY: TEXT"), so the outputs of two platforms compare line by line.
 * Exit status 0 when the script ran to its end, 2 on a usage or loading problem. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime under -std=c11 */
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
static HMODULE lib;
static void *symbol(const char *name) { return (void *)GetProcAddress(lib, name); }
static double seconds(void) {
    LARGE_INTEGER t, f;
    QueryPerformanceCounter(&t);
    QueryPerformanceFrequency(&f);
    return (double)t.QuadPart / (double)f.QuadPart;
}
static int load(const char *path) { lib = LoadLibraryA(path); return lib != NULL; }
static void unload(void) { FreeLibrary(lib); }
#else
#include <dlfcn.h>
#include <time.h>
static void *lib;
static double seconds(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
static void *symbol(const char *name) { return dlsym(lib, name); }
static int load(const char *path) {
    lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) fprintf(stderr, "%s\n", dlerror());
    return lib != NULL;
}
static void unload(void) { dlclose(lib); }
#endif

typedef unsigned int VR;

static void *fn(const char *name) {
    void *f = symbol(name);
    if (!f) { fprintf(stderr, "missing %s\n", name); exit(2); }
    return f;
}

/* FMI 2.0: the logger gets a printf format and its arguments. */
typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *(*allocate)(size_t, size_t);
    void (*release)(void *);
    void (*step_finished)(void *, int);
    void *env;
} Callbacks2;

static void logger2(void *env, const char *name, int status, const char *category, const char *format, ...) {
    char text[2048];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    printf("log %d %s: %s\n", status, category, text);
    (void)env; (void)name;
}

/* FMI 3.0: the message is plain text. */
static void logger3(void *env, int status, const char *category, const char *message) {
    printf("log %d %s: %s\n", status, category, message);
    (void)env;
}

static int version;
static const char *guid;
static void *instance;
static void *saved, *copy; /* FMU states */
static char *blob;
static size_t blob_size;
static double now;
static Callbacks2 callbacks2;
static bool event_mode; /* FMI 3.0 instance made with eventModeUsed and earlyReturnAllowed */

static void status(const char *call, int s) { printf("status %s %d\n", call, s); }

static void instantiate(const char *name, bool events) {
    event_mode = events;
    if (version == 2) {
        void *(*f)(const char *, int, const char *, const char *, const Callbacks2 *, int, int) = fn("fmi2Instantiate");
        instance = f(name, 1, guid, "file:///tmp", &callbacks2, 0, 0);
    } else {
        void *(*f)(const char *, const char *, const char *, bool, bool, bool, bool, const VR *, size_t, void *,
                   void (*)(void *, int, const char *, const char *), void *) = fn("fmi3InstantiateCoSimulation");
        instance = f(name, guid, "/tmp", false, false, events, events, NULL, 0, NULL, logger3, NULL);
    }
    printf("instantiated %s\n", instance ? "yes" : "no");
    now = 0.0;
}

static void set_one(const char *kind, VR vr, const char *text) {
    int s;
    if (!strcmp(kind, "real")) {
        double v = strtod(text, NULL);
        if (version == 2) {
            int (*f)(void *, const VR *, size_t, const double *) = fn("fmi2SetReal");
            s = f(instance, &vr, 1, &v);
        } else {
            int (*f)(void *, const VR *, size_t, const double *, size_t) = fn("fmi3SetFloat64");
            s = f(instance, &vr, 1, &v, 1);
        }
    } else if (!strcmp(kind, "enum")) {
        long long v = strtoll(text, NULL, 10);
        if (version == 2) {
            int i = (int)v;
            int (*f)(void *, const VR *, size_t, const int *) = fn("fmi2SetInteger");
            s = f(instance, &vr, 1, &i);
        } else {
            int64_t i = v;
            int (*f)(void *, const VR *, size_t, const int64_t *, size_t) = fn("fmi3SetInt64");
            s = f(instance, &vr, 1, &i, 1);
        }
    } else {
        int b = atoi(text) != 0;
        if (version == 2) {
            int (*f)(void *, const VR *, size_t, const int *) = fn("fmi2SetBoolean");
            s = f(instance, &vr, 1, &b);
        } else {
            bool v = b;
            int (*f)(void *, const VR *, size_t, const bool *, size_t) = fn("fmi3SetBoolean");
            s = f(instance, &vr, 1, &v, 1);
        }
    }
    status(kind, s);
}

/* FMI 3.0 event mode: update the discrete states until settled, then back to step mode. */
static void leave_event_mode(void) {
    int (*update)(void *, bool *, bool *, bool *, bool *, bool *, double *) = fn("fmi3UpdateDiscreteStates");
    int (*step_mode)(void *) = fn("fmi3EnterStepMode");
    bool again = true, terminate, nominals, values, next_defined;
    double next;
    int s = 0, rounds = 0;
    while (again && s == 0 && rounds++ < 10) s = update(instance, &again, &terminate, &nominals, &values, &next_defined, &next);
    status("update", s);
    status("stepmode", step_mode(instance));
}

/* FMI 3.0 with early return: N steps of H on a fixed grid, each cut at its events. */
static void event_steps(double h, long n) {
    int (*f)(void *, double, double, bool, bool *, bool *, bool *, double *) = fn("fmi3DoStep");
    int (*event)(void *) = fn("fmi3EnterEventMode");
    double start = now;
    int s = 0;
    long k, events = 0;
    for (k = 1; k <= n && s == 0; k++) {
        double grid = start + (double)k * h;
        while (now < grid && s == 0) {
            bool needed, terminate, early;
            double last;
            s = f(instance, now, grid - now, true, &needed, &terminate, &early, &last);
            if (s != 0) break;
            if (early && last < grid) {
                printf("real 0 %.17g\n", last);
                now = last;
                events++;
                status("event", event(instance));
                leave_event_mode();
            } else {
                now = grid;
            }
        }
    }
    printf("status events %d after %ld steps, %ld events\n", s, k - 1, events);
}

static void initialize(void) {
    if (version == 2) {
        int (*setup)(void *, int, double, double, int, double) = fn("fmi2SetupExperiment");
        int (*enter)(void *) = fn("fmi2EnterInitializationMode");
        status("setup", setup(instance, 0, 0.0, 0.0, 0, 0.0));
        status("enter", enter(instance));
    } else {
        int (*enter)(void *, bool, double, double, bool, double) = fn("fmi3EnterInitializationMode");
        status("enter", enter(instance, false, 0.0, 0.0, false, 0.0));
    }
    int (*exit_init)(void *) = fn(version == 2 ? "fmi2ExitInitializationMode" : "fmi3ExitInitializationMode");
    status("exit", exit_init(instance));
    now = 0.0;
    if (event_mode) leave_event_mode();
}

static void steps(double h, long n) {
    int s = 0;
    long k;
    for (k = 0; k < n && s == 0; k++) {
        if (version == 2) {
            int (*f)(void *, double, double, int) = fn("fmi2DoStep");
            s = f(instance, now, h, 1);
        } else {
            bool event, terminate, early;
            double last;
            int (*f)(void *, double, double, bool, bool *, bool *, bool *, double *) = fn("fmi3DoStep");
            s = f(instance, now, h, true, &event, &terminate, &early, &last);
        }
        if (s == 0) now += h;
    }
    printf("status step %d after %ld\n", s, k);
}

static int read_reals(const VR *vr, size_t n, double *v) {
    if (version == 2) {
        int (*f)(void *, const VR *, size_t, double *) = fn("fmi2GetReal");
        return f(instance, vr, n, v);
    }
    int (*f)(void *, const VR *, size_t, double *, size_t) = fn("fmi3GetFloat64");
    return f(instance, vr, n, v, n);
}

static void get_reals(VR *vr, size_t n) {
    double v[64];
    int s = read_reals(vr, n, v);
    status("get", s);
    for (size_t i = 0; i < n && s == 0; i++) printf("real %u %.17g\n", vr[i], v[i]);
}

static void get_ints(VR *vr, size_t n) {
    int v[64], s;
    if (version == 2) {
        int (*f)(void *, const VR *, size_t, int *) = fn("fmi2GetInteger");
        s = f(instance, vr, n, v);
    } else {
        int32_t w[64];
        int (*f)(void *, const VR *, size_t, int32_t *, size_t) = fn("fmi3GetInt32");
        s = f(instance, vr, n, w, n);
        for (size_t i = 0; i < n; i++) v[i] = w[i];
    }
    status("int", s);
    for (size_t i = 0; i < n && s == 0; i++) printf("int %u %d\n", vr[i], v[i]);
}

static void get_string(VR vr) {
    const char *v = NULL;
    int s;
    if (version == 2) {
        int (*f)(void *, const VR *, size_t, const char **) = fn("fmi2GetString");
        s = f(instance, &vr, 1, &v);
    } else {
        int (*f)(void *, const VR *, size_t, const char **, size_t) = fn("fmi3GetString");
        s = f(instance, &vr, 1, &v, 1);
    }
    status("string", s);
    if (s == 0) printf("string %u %s\n", vr, v);
}

#define NAME(two, three) (version == 2 ? two : three)

static void state_command(const char *cmd) {
    if (!strcmp(cmd, "save")) {
        int (*f)(void *, void **) = fn(NAME("fmi2GetFMUstate", "fmi3GetFMUState"));
        status(cmd, f(instance, &saved));
    } else if (!strcmp(cmd, "serialize")) {
        int (*size_of)(void *, void *, size_t *) = fn(NAME("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize"));
        int (*write)(void *, void *, char *, size_t) = fn(NAME("fmi2SerializeFMUstate", "fmi3SerializeFMUState"));
        int s = size_of(instance, saved, &blob_size);
        status("size", s);
        free(blob);
        blob = malloc(blob_size ? blob_size : 1);
        status(cmd, write(instance, saved, blob, blob_size));
        printf("serialized %zu bytes\n", blob_size);
    } else if (!strcmp(cmd, "deserialize") || !strcmp(cmd, "truncated")) {
        int (*f)(void *, const char *, size_t, void **) = fn(NAME("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"));
        status(cmd, f(instance, blob, !strcmp(cmd, "truncated") ? blob_size - 1 : blob_size, &copy));
    } else if (!strcmp(cmd, "restore")) {
        int (*f)(void *, void *) = fn(NAME("fmi2SetFMUstate", "fmi3SetFMUState"));
        status(cmd, f(instance, copy));
        double t;
        VR time_vr = 0; /* time: the independent variable, vr 0 in both versions */
        if (read_reals(&time_vr, 1, &t) == 0) now = t;
    } else if (!strcmp(cmd, "reset")) {
        int (*f)(void *) = fn(NAME("fmi2Reset", "fmi3Reset"));
        status(cmd, f(instance));
        now = 0.0;
    } else if (!strcmp(cmd, "free")) {
        int (*free_state)(void *, void **) = fn(NAME("fmi2FreeFMUstate", "fmi3FreeFMUState"));
        int (*terminate)(void *) = fn(NAME("fmi2Terminate", "fmi3Terminate"));
        void (*free_instance)(void *) = fn(NAME("fmi2FreeInstance", "fmi3FreeInstance"));
        if (saved) status("free_state", free_state(instance, &saved));
        if (copy) status("free_state", free_state(instance, &copy));
        status("terminate", terminate(instance));
        free_instance(instance);
        instance = NULL;
    } else {
        fprintf(stderr, "unknown command %s\n", cmd);
        exit(2);
    }
}

int main(int argc, char **argv) {
    if (argc != 4 || (strcmp(argv[1], "2") && strcmp(argv[1], "3"))) {
        fprintf(stderr, "usage: %s 2|3 LIBRARY GUID < SCRIPT\n", argv[0]);
        return 2;
    }
    version = atoi(argv[1]);
    guid = argv[3];
    if (!load(argv[2])) { fprintf(stderr, "cannot load %s\n", argv[2]); return 2; }
    callbacks2.logger = logger2;
    callbacks2.allocate = calloc;
    callbacks2.release = free;
    const char *(*get_version)(void) = fn(NAME("fmi2GetVersion", "fmi3GetVersion"));
    printf("version %s\n", get_version());
    char line[4096];
    while (fgets(line, sizeof line, stdin)) {
        line[strcspn(line, "\r\n")] = 0;
        if (line[0] == '#') { printf("%s\n", line); continue; }
        char *cmd = strtok(line, " ");
        if (!cmd) continue;
        if (!strcmp(cmd, "new") || (version == 3 && !strcmp(cmd, "new_events"))) {
            instantiate(strtok(NULL, " "), !strcmp(cmd, "new_events"));
            if (!instance) return 1;
        } else if (!strcmp(cmd, "real") || !strcmp(cmd, "enum") || !strcmp(cmd, "bool")) {
            char *vr = strtok(NULL, " "), *value = strtok(NULL, " ");
            set_one(cmd, (VR)strtoul(vr, NULL, 10), value);
        } else if (!strcmp(cmd, "init")) {
            initialize();
        } else if (!strcmp(cmd, "step")) {
            char *h = strtok(NULL, " "), *n = strtok(NULL, " ");
            steps(strtod(h, NULL), strtol(n, NULL, 10));
        } else if (version == 3 && !strcmp(cmd, "events")) {
            char *h = strtok(NULL, " "), *n = strtok(NULL, " ");
            event_steps(strtod(h, NULL), strtol(n, NULL, 10));
        } else if (!strcmp(cmd, "get") || !strcmp(cmd, "int")) {
            VR vr[64];
            size_t n = 0;
            char *t;
            while (n < 64 && (t = strtok(NULL, " "))) vr[n++] = (VR)strtoul(t, NULL, 10);
            if (!strcmp(cmd, "get")) get_reals(vr, n); else get_ints(vr, n);
        } else if (!strcmp(cmd, "clock")) {
            printf("clock %.9f\n", seconds());
        } else if (!strcmp(cmd, "string")) {
            get_string((VR)strtoul(strtok(NULL, " "), NULL, 10));
        } else {
            state_command(cmd);
        }
        fflush(stdout);
    }
    free(blob);
    unload();
    return 0;
}
