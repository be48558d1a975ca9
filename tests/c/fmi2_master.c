/* A minimal FMI 2.0 co-simulation master in C, calling the exported functions of an FMU
 * binary as a real master does (dlopen, fmi2* by name). Used for valgrind memcheck in CI:
 *   fmi2_master LIBRARY.so GUID [STEPS] [STEP_SIZE]
 * instantiates two instances, runs the default experiment in steps, reads the state,
 * takes, serializes, deserializes and restores FMU states, resets, and frees everything.
 * Exit status 0 when every call returned what it should. */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *C;
typedef int Status;
typedef struct {
    void (*logger)(void *, const char *, Status, const char *, const char *, ...);
    void *(*allocate)(size_t, size_t);
    void (*release)(void *);
    void (*step_finished)(void *, Status);
    void *env;
} Callbacks;

static void logger(void *env, const char *name, Status status, const char *category, const char *format, ...) {
    char text[1024];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    if (status > 0) fprintf(stderr, "[%s] %s: %s\n", name, category, text);
    (void)env;
}

static void *lib;
static void *fn(const char *name) {
    void *f = dlsym(lib, name);
    if (!f) { fprintf(stderr, "missing %s\n", name); exit(2); }
    return f;
}
#define CHECK(call, want) do { Status s_ = (call); if (s_ != (want)) { fprintf(stderr, "%s:%d: %s gave %d\n", __FILE__, __LINE__, #call, s_); return 1; } } while (0)

int main(int argc, char **argv) {
    if (argc < 3) { fprintf(stderr, "usage: %s LIBRARY.so GUID [STEPS] [STEP_SIZE]\n", argv[0]); return 2; }
    int steps = argc > 3 ? atoi(argv[3]) : 1000;
    double h = argc > 4 ? atof(argv[4]) : 1e-5;
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    C (*instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int) = fn("fmi2Instantiate");
    void (*free_instance)(C) = fn("fmi2FreeInstance");
    Status (*setup)(C, int, double, double, int, double) = fn("fmi2SetupExperiment");
    Status (*enter)(C) = fn("fmi2EnterInitializationMode");
    Status (*exit_init)(C) = fn("fmi2ExitInitializationMode");
    Status (*do_step)(C, double, double, int) = fn("fmi2DoStep");
    Status (*get_real)(C, const unsigned *, size_t, double *) = fn("fmi2GetReal");
    Status (*set_real)(C, const unsigned *, size_t, const double *) = fn("fmi2SetReal");
    Status (*get_string)(C, const unsigned *, size_t, const char **) = fn("fmi2GetString");
    Status (*get_state)(C, void **) = fn("fmi2GetFMUstate");
    Status (*set_state)(C, void *) = fn("fmi2SetFMUstate");
    Status (*free_state)(C, void **) = fn("fmi2FreeFMUstate");
    Status (*size_of)(C, void *, size_t *) = fn("fmi2SerializedFMUstateSize");
    Status (*serialize)(C, void *, char *, size_t) = fn("fmi2SerializeFMUstate");
    Status (*deserialize)(C, const char *, size_t, void **) = fn("fmi2DeSerializeFMUstate");
    Status (*terminate)(C) = fn("fmi2Terminate");
    Status (*reset)(C) = fn("fmi2Reset");

    Callbacks cb = {logger, calloc, free, NULL, NULL};
    C a = instantiate("a", 1, argv[2], "file:///tmp", &cb, 0, 0);
    C b = instantiate("b", 1, argv[2], "file:///tmp", &cb, 0, 1);
    if (!a || !b) { fprintf(stderr, "instantiate failed\n"); return 1; }
    const unsigned state_vr[4] = {20, 21, 22, 23}; /* x1, x3, v1, v3 */
    const unsigned gravity_vr = 9, phase_vr = 56;
    const double g = 9.81;
    CHECK(set_real(b, &gravity_vr, 1, &g), 0);
    C both[2] = {a, b};
    for (int i = 0; i < 2; i++) {
        CHECK(setup(both[i], 0, 0.0, 0.0, 0, 0.0), 0);
        CHECK(enter(both[i]), 0);
        CHECK(exit_init(both[i]), 0);
    }
    double x[4];
    void *saved = NULL;
    for (int k = 0; k < steps; k++) {
        for (int i = 0; i < 2; i++) {
            CHECK(do_step(both[i], k * h, h, 1), 0);
            CHECK(get_real(both[i], state_vr, 4, x), 0);
        }
        if (k == steps / 2) CHECK(get_state(a, &saved), 0);
    }
    const char *phase = NULL;
    CHECK(get_string(a, &phase_vr, 1, &phase), 0);
    printf("a: x = (%.9g, %.9g), v = (%.9g, %.9g), phase %s\n", x[0], x[1], x[2], x[3], phase);
    size_t n = 0;
    CHECK(size_of(a, saved, &n), 0);
    char *blob = malloc(n);
    CHECK(serialize(a, saved, blob, n), 0);
    void *copy = NULL;
    CHECK(deserialize(a, blob, n, &copy), 0);
    CHECK(set_state(a, copy), 0);
    CHECK(deserialize(a, blob, n - 1, &copy), 3); /* truncated: refused, *copy kept */
    CHECK(reset(a), 0);
    CHECK(set_state(a, saved), 0);
    CHECK(free_state(a, &saved), 0);
    CHECK(free_state(a, &copy), 0);
    free(blob);
    CHECK(terminate(a), 0);
    CHECK(terminate(b), 0);
    free_instance(a);
    free_instance(b);
    dlclose(lib);
    return 0;
}
