/*
 * A deterministic random driver of one FMU's FMI entry points (FMI 2 or 3, either model),
 * linked directly with the FMU's C sources as gantrytau/fmu/build.py renders them, and built with
 * -fsanitize=address,undefined by tests/test_hostile_fmu.py:
 *
 *     gcc -std=c99 -g -O0|-O1 -fsanitize=address,undefined -fno-sanitize-recover=all -DFUZZ_FMI=2|3
 *         -I SOURCES -I FMI_HEADERS fuzz_fmi.c SOURCES/\*.c -lm
 *
 * (SOURCES: the FMU's sources/ with its config.h; FMI_HEADERS: fmpy's c-code folder.)
 *     fuzz_fmi RESOURCE_DIR SEED COUNT [FIRST]
 *
 * Runs sequences FIRST .. FIRST + COUNT - 1 (FIRST defaults to 0); sequence k draws its calls
 * from (SEED, k) alone, so `fuzz_fmi RESOURCE_DIR SEED 1 k` replays it. Each sequence is a
 * random walk over the FMI calls, mostly legal, often not: instantiate (wrong or null token,
 * name and resources; two instances at once), set start values (hostile floats, ints, bytes and
 * strings), null arrays, wrong counts, wrong value references, enter and exit initialization,
 * doStep with odd communication points and steps, reset, terminate, free, unsupported calls,
 * calls on a freed (null) instance. Every instance is freed at the end (leaks are reported).
 *
 * It fails (exit 1, printing the sequence) on a crash or sanitizer report, or when
 *   - a get returns OK with a Float64 (FMI 2: Real) value that is not finite;
 *   - a set returns OK with a Float64 or Int32 value that is not finite or outside the range
 *     config.h gives its variable;
 *   - a get or set returns OK with a value reference of no variable of its type, a null array
 *     or (FMI 3) nValues != nValueReferences, or a set of an output;
 *   - a doStep returns OK or Warning with a step that is not positive and finite;
 *   - (FMI 3) a getBoolean returns OK and a byte that is not 0 or 1;
 *   - a call on an instance returns Error or Fatal without logging a message (when the
 *     instance has a logger);
 *   - a status is not one of the FMI statuses, or a logged message is not a valid string.
 * On success it prints "fuzz_fmi: N sequences, M calls ... no failure".
 */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if FUZZ_FMI == 2
#include "fmi2Functions.h"
#elif FUZZ_FMI == 3
#include "fmi3Functions.h"
#else
#error "compile with -DFUZZ_FMI=2 or -DFUZZ_FMI=3"
#endif
#include "fmu_core.h"
#define FMU_CORE_DEFINITIONS
#include "config.h"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/common_interface_defs.h>
#endif

/* ---------------------------------------------------------------- the trace of a sequence */

static char trace[1 << 16];
static size_t trace_length;
static unsigned long long run_seed;
static long sequence_number;

/* appends a line; when the buffer fills, its older half goes (the end of a sequence matters most) */
static void note(const char *format, ...)
{
    static const char cut[] = "... (earlier calls left out)\n";
    va_list args;
    int n;
    if (trace_length + 1024 >= sizeof trace) {
        const size_t keep = sizeof trace / 2;
        memmove(trace + sizeof cut - 1, trace + trace_length - keep, keep);
        memcpy(trace, cut, sizeof cut - 1);
        trace_length = sizeof cut - 1 + keep;
    }
    va_start(args, format);
    n = vsnprintf(trace + trace_length, 1000, format, args);
    va_end(args);
    if (n > 0) trace_length += (size_t)n < 999 ? (size_t)n : 999;
}

static void print_trace(void)
{
    fprintf(stderr, "fuzz_fmi (FMI %d, %s): seed %llu, sequence %ld; replay: fuzz_fmi RESOURCES %llu 1 %ld\n%.*s\n",
            FUZZ_FMI, FMU_MODEL_NAME, run_seed, sequence_number, run_seed, sequence_number, (int)trace_length, trace);
}

static void fail(const char *format, ...)
{
    char message[1024];
    va_list args;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    note("FAILURE: %s\n", message);
    print_trace();
    exit(1);
}

/* ---------------------------------------------------------------- random numbers (splitmix64) */

static unsigned long long rng_state;

static unsigned long long next_u64(void)
{
    unsigned long long z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static unsigned below(unsigned n) { return n == 0 ? 0 : (unsigned)(next_u64() % n); }
static int chance(unsigned percent) { return below(100) < percent; }
static double uniform(double lo, double hi)
{
    return lo + (hi - lo) * ((double)(next_u64() >> 11) / 9007199254740992.0); /* 53 random bits */
}

/* ---------------------------------------------------------------- the log */

static int messages_in_call;
static int error_messages_in_call;

static void record(int status, const char *category, const char *message)
{
    if (status < 0 || status > 4) fail("logged with status %d", status);
    if (category == NULL || message == NULL) fail("logged a null category or message");
    if (strlen(category) > 100 || strlen(message) > 4000) fail("logged an overlong category or message");
    ++messages_in_call;
    if (status >= 3) ++error_messages_in_call;
    note("    log %d %s: %.160s\n", status, category, message);
}

#if FUZZ_FMI == 2
static void logger(fmi2ComponentEnvironment environment, fmi2String instance_name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    char text[4096];
    va_list args;
    (void)environment;
    if (instance_name == NULL) fail("logged a null instance name");
    /* the message is a printf format (FMI 2): the FMU must have doubled every '%' of its text */
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    record((int)status, category, text);
}
static const fmi2CallbackFunctions callbacks = { logger, calloc, free, NULL, NULL };
static const fmi2CallbackFunctions no_logger = { NULL, calloc, free, NULL, NULL };
typedef fmi2Component handle;
#else
static void logger(fmi3InstanceEnvironment environment, fmi3Status status, fmi3String category, fmi3String message)
{
    (void)environment;
    record((int)status, category, message);
}
typedef fmi3Instance handle;
#endif

/* ---------------------------------------------------------------- hostile values */

static const char *resource_directory; /* argv[1] */
static char resource_uri[2048];
static char long_text[5000];

static double hostile_double(const fmu_variable *v)
{
    const double lo = v != NULL && v->bounded ? v->min : -10.0, hi = v != NULL && v->bounded ? v->max : 10.0;
    switch (below(24)) {
    case 0: return NAN;
    case 1: return -NAN;
    case 2: return INFINITY;
    case 3: return -INFINITY;
    case 4: return DBL_MAX;
    case 5: return -DBL_MAX;
    case 6: return 1e308;
    case 7: return -1e308;
    case 8: return DBL_MIN;
    case 9: return 4.9406564584124654e-324;
    case 10: return -0.0;
    case 11: return 1e-300;
    case 12: return 1e300;
    case 13: return nextafter(lo, -INFINITY);
    case 14: return nextafter(hi, INFINITY);
    case 15: {
        double x;
        unsigned long long bits = next_u64();
        memcpy(&x, &bits, sizeof x);
        return x;
    }
    case 16: return lo;
    case 17: return hi;
    case 18: return uniform(-1e6, 1e6);
    default: return uniform(lo, hi);
    }
}

static int hostile_int(const fmu_variable *v)
{
    switch (below(10)) {
    case 0: return INT_MIN;
    case 1: return INT_MAX;
    case 2: return -1;
    case 3: return (int)(unsigned)next_u64();
    case 4: return v != NULL && v->bounded ? (int)v->max + 1 : 3;
    default: return v != NULL && v->bounded ? (int)v->min + (int)below((unsigned)(v->max - v->min) + 1) : (int)below(4);
    }
}

static const char *hostile_string(void)
{
    static const char *const strings[] = { "short_path", "long_path", "short_path", "long_path", "", "no_such_path",
                                           "../short_path", "/etc/passwd", "a/b", "%s%s%n%x%%", "short_path\n",
                                           "\xff\xfe\x80", "..", "cosim_path" };
    switch (below(8)) {
    case 0: return NULL;
    case 1: return long_text + sizeof long_text - 1 - 255; /* 255 characters: the longest allowed */
    case 2: return long_text + sizeof long_text - 1 - 256;
    case 3: return long_text;
    default: return strings[below(sizeof strings / sizeof strings[0])];
    }
}

static double hostile_time(void)
{
    switch (below(10)) {
    case 0: return NAN;
    case 1: return INFINITY;
    case 2: return -1.0;
    case 3: return 1e300;
    case 4: return uniform(0.0, 100.0);
    default: return 0.0;
    }
}

/* ---------------------------------------------------------------- value references */

static unsigned vr_of_type(fmu_type type)
{
    int k, count = 0, pick;
    for (k = 0; k < FMU_N_VARIABLES; ++k) count += fmu_variables[k].type == type;
    if (count == 0) return 0;
    pick = (int)below((unsigned)count);
    for (k = 0; k < FMU_N_VARIABLES; ++k) {
        if (fmu_variables[k].type == type && pick-- == 0) return fmu_variables[k].value_reference;
    }
    return 0;
}

static unsigned settable_vr(fmu_type type)
{
    int tries;
    for (tries = 0; tries < 50; ++tries) {
        const unsigned vr = vr_of_type(type);
        const fmu_variable *v = &fmu_variables[vr];
        if (v->type == type && v->causality != FMU_OUTPUT && v->index >= 0) return vr;
    }
    return vr_of_type(type);
}

static unsigned hostile_vr(fmu_type type, int for_set)
{
    switch (below(20)) {
    case 0: return (unsigned)FMU_N_VARIABLES;
    case 1: return UINT_MAX;
    case 2: return (unsigned)next_u64();
    case 3:
    case 4: return below(FMU_N_VARIABLES); /* any type */
    default: return for_set ? settable_vr(type) : vr_of_type(type);
    }
}

static const fmu_variable *variable(unsigned vr)
{
    return vr < (unsigned)FMU_N_VARIABLES && fmu_variables[vr].value_reference == vr ? &fmu_variables[vr] : NULL;
}

/* ---------------------------------------------------------------- statuses */

static long calls, errors, sets_refused, steps_done, outputs_read;

static const char *const status_names[] = { "OK", "Warning", "Discard", "Error", "Fatal" };

/* before a call */
static void begin(void)
{
    messages_in_call = 0;
    error_messages_in_call = 0;
    ++calls;
}

/* after a call on an instance (or an instantiation) that has a logger */
static int end(const char *what, int status, int expect_message)
{
    if (status < 0 || status > 4) fail("%s returned %d, not an FMI status", what, status);
    note("  -> %s\n", status_names[status]);
    if (status >= 3) {
        ++errors;
        if (expect_message && error_messages_in_call == 0) fail("%s returned %s without logging a message", what,
                                                                status_names[status]);
    }
    return status;
}

/* ---------------------------------------------------------------- instances */

typedef struct {
    handle c;
    int logged;   /* has a logger: an error must come with a message */
    double time;  /* where the FMU should be: the start time, then each successful step's end */
    int phase;    /* what the driver believes, to steer towards deep states (not an oracle) */
} slot;

enum { NONE = 0, INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED };

static void instantiate(slot *s)
{
    const char *name = "fuzz", *token = FMU_INSTANTIATION_TOKEN, *resources;
    int variant = (int)below(100), status;
#if FUZZ_FMI == 2
    const fmi2CallbackFunctions *functions = &callbacks;
    fmi2Type type = fmi2CoSimulation;
    resources = resource_uri;
#else
    resources = resource_directory;
#endif
    s->logged = 1;
    if (variant < 4) token = "{00000000-0000-0000-0000-000000000000}";
    else if (variant < 6) token = NULL;
    else if (variant < 8) name = NULL;
    else if (variant < 10) name = long_text;
    else if (variant < 12) resources = NULL;
    else if (variant < 14) resources = "file:///no/such/folder%zz%";
    else if (variant < 15) resources = long_text;
#if FUZZ_FMI == 2
    else if (variant < 17) type = fmi2ModelExchange;
    else if (variant < 19) {
        functions = chance(50) ? NULL : &no_logger;
        s->logged = 0;
    }
    note("fmi2Instantiate(%s, token %s, resources %.60s, variant %d)\n", name ? "name" : "NULL",
         token ? "given" : "NULL", resources ? resources : "NULL", variant);
    begin();
    s->c = fmi2Instantiate(name, type, token, resources, functions, fmi2False, chance(50));
#else
    else if (variant < 17) s->logged = 0;
    note("fmi3InstantiateCoSimulation(%s, token %s, resources %.60s, variant %d)\n", name ? "name" : "NULL",
         token ? "given" : "NULL", resources ? resources : "NULL", variant);
    begin();
    if (variant >= 17 && variant < 19) {
        s->c = fmi3InstantiateCoSimulation(name, token, resources, fmi3False, fmi3False, fmi3True, fmi3False, NULL, 0,
                                           NULL, logger, NULL); /* event mode: refused */
    } else {
        s->c = fmi3InstantiateCoSimulation(name, token, resources, fmi3False, chance(50), fmi3False, chance(50), NULL,
                                           below(3), NULL, s->logged ? logger : NULL, NULL);
    }
#endif
    status = s->c == NULL ? 3 : 0;
    end("instantiate", status, s->logged);
    s->phase = s->c == NULL ? NONE : INSTANTIATED;
    s->time = 0.0;
}

static void free_slot(slot *s)
{
    note("freeInstance\n");
    begin();
#if FUZZ_FMI == 2
    fmi2FreeInstance(s->c);
#else
    fmi3FreeInstance(s->c);
#endif
    s->c = NULL;
    s->phase = NONE;
}

/* a call on slot s's instance: traced, its status checked */
#define CALL(what, expression) (note("%s\n", what), begin(), end(what, (int)(expression), s->c != NULL && s->logged))

static void enter_initialization(slot *s)
{
    const int hostile = chance(15), stop_defined = chance(50);
    const double start = hostile ? hostile_time() : 0.0;
    const double stop = hostile ? hostile_time() : (chance(50) ? 0.05 : 100.0);
    char what[160];
    int status;
#if FUZZ_FMI == 2
    snprintf(what, sizeof what, "fmi2SetupExperiment(start %g, stop %s %g)", start,
             stop_defined ? "defined" : "undefined", stop);
    status = CALL(what, fmi2SetupExperiment(s->c, fmi2False, 0.0, start, stop_defined, stop));
    if (status >= 3 && chance(70)) return;
    status = CALL("fmi2EnterInitializationMode", fmi2EnterInitializationMode(s->c));
#else
    snprintf(what, sizeof what, "fmi3EnterInitializationMode(start %g, stop %s %g)", start,
             stop_defined ? "defined" : "undefined", stop);
    status = CALL(what, fmi3EnterInitializationMode(s->c, chance(50), uniform(-1, 1), start, stop_defined, stop));
#endif
    if (status < 3) {
        s->phase = INITIALIZATION;
        s->time = start;
    }
}

static void exit_initialization(slot *s)
{
#if FUZZ_FMI == 2
    const int status = CALL("fmi2ExitInitializationMode", fmi2ExitInitializationMode(s->c));
#else
    const int status = CALL("fmi3ExitInitializationMode", fmi3ExitInitializationMode(s->c));
#endif
    if (status < 3) s->phase = STEPPING;
}

static double hostile_step(void)
{
    switch (below(30)) {
    case 0: return 0.0;
    case 1: return -1e-3;
    case 2: return NAN;
    case 3: return INFINITY;
    case 4: return 1e300;
    case 5: return DBL_MAX;
    case 6: return 4.9406564584124654e-324;
    case 7: return 1e-300;
    case 8: return 1e-9;
    case 9: return 0.5;
    case 10: return 10.0;
    case 11: return uniform(0.0, 0.1);
    case 12: return 0.01;
    default: return 1e-3;
    }
}

static void do_step(slot *s, double step)
{
    double point = s->time;
    char what[160];
    int status;
    switch (below(25)) {
    case 0: point = 0.0; break;
    case 1: point = NAN; break;
    case 2: point = s->time + 1.0; break;
    case 3: point = s->time + 1e-12; break;
    default: break;
    }
#if FUZZ_FMI == 2
    snprintf(what, sizeof what, "fmi2DoStep(%.17g, %.17g)", point, step);
    status = CALL(what, fmi2DoStep(s->c, point, step, fmi2True));
#else
    {
        fmi3Boolean event = fmi3True, terminate = fmi3True, early = fmi3True;
        fmi3Float64 last = NAN;
        const int null_outputs = chance(10);
        snprintf(what, sizeof what, "fmi3DoStep(%.17g, %.17g%s)", point, step, null_outputs ? ", null outputs" : "");
        status = null_outputs ? CALL(what, fmi3DoStep(s->c, point, step, fmi3True, NULL, NULL, NULL, NULL))
                              : CALL(what, fmi3DoStep(s->c, point, step, fmi3True, &event, &terminate, &early, &last));
        if (status == 0 && !null_outputs && !isfinite(last)) fail("fmi3DoStep: OK with lastSuccessfulTime %g", last);
    }
#endif
    if (status <= 1 && !(step > 0.0 && isfinite(step) && isfinite(point)))
        fail("doStep accepted the step %g from %g", step, point);
    if (status <= 1) {
        s->time = point + step;
        ++steps_done;
    } else if (status >= 3) {
        s->phase = TERMINATED; /* failed: only get, terminate, reset, free */
    }
}

/* ---------------------------------------------------------------- get and set */

static const fmu_type types[4] = { FMU_REAL, FMU_INTEGER, FMU_BOOLEAN, FMU_STRING };
#if FUZZ_FMI == 2
static const char *const type_names[4] = { "Real", "Integer", "Boolean", "String" };
#else
static const char *const type_names[4] = { "Float64", "Int32", "Boolean", "String" };
#endif

static size_t element_size(fmu_type type)
{
#if FUZZ_FMI == 2
    switch (type) {
    case FMU_REAL: return sizeof(fmi2Real);
    case FMU_INTEGER: return sizeof(fmi2Integer);
    case FMU_BOOLEAN: return sizeof(fmi2Boolean);
    case FMU_STRING: return sizeof(fmi2String);
    }
#else
    switch (type) {
    case FMU_REAL: return sizeof(fmi3Float64);
    case FMU_INTEGER: return sizeof(fmi3Int32);
    case FMU_BOOLEAN: return sizeof(fmi3Boolean);
    case FMU_STRING: return sizeof(fmi3String);
    }
#endif
    return 8;
}

static size_t hostile_count(void)
{
    switch (below(12)) {
    case 0: return 0;
    case 1: return (size_t)FMU_N_VARIABLES + below(FMU_N_VARIABLES);
    default: return 1 + below(6);
    }
}

static int call_get(slot *s, fmu_type type, const unsigned *vr, size_t nvr, void *values, size_t nvalues)
{
    char what[160];
#if FUZZ_FMI == 2
    (void)nvalues;
    snprintf(what, sizeof what, "fmi2Get%s(n = %lu%s%s)", type_names[type], (unsigned long)nvr, vr ? "" : ", vr NULL",
             values ? "" : ", values NULL");
    switch (type) {
    case FMU_REAL: return CALL(what, fmi2GetReal(s->c, vr, nvr, (fmi2Real *)values));
    case FMU_INTEGER: return CALL(what, fmi2GetInteger(s->c, vr, nvr, (fmi2Integer *)values));
    case FMU_BOOLEAN: return CALL(what, fmi2GetBoolean(s->c, vr, nvr, (fmi2Boolean *)values));
    case FMU_STRING: return CALL(what, fmi2GetString(s->c, vr, nvr, (fmi2String *)values));
    }
#else
    snprintf(what, sizeof what, "fmi3Get%s(nvr = %lu, nValues = %lu%s%s)", type_names[type], (unsigned long)nvr,
             (unsigned long)nvalues, vr ? "" : ", vr NULL", values ? "" : ", values NULL");
    switch (type) {
    case FMU_REAL: return CALL(what, fmi3GetFloat64(s->c, vr, nvr, (fmi3Float64 *)values, nvalues));
    case FMU_INTEGER: return CALL(what, fmi3GetInt32(s->c, vr, nvr, (fmi3Int32 *)values, nvalues));
    case FMU_BOOLEAN: return CALL(what, fmi3GetBoolean(s->c, vr, nvr, (fmi3Boolean *)values, nvalues));
    case FMU_STRING: return CALL(what, fmi3GetString(s->c, vr, nvr, (fmi3String *)values, nvalues));
    }
#endif
    return 0;
}

static int call_set(slot *s, fmu_type type, const unsigned *vr, size_t nvr, const void *values, size_t nvalues,
                    const char *shown)
{
    char what[400];
#if FUZZ_FMI == 2
    (void)nvalues;
    snprintf(what, sizeof what, "fmi2Set%s(n = %lu%s%s: %s)", type_names[type], (unsigned long)nvr,
             vr ? "" : ", vr NULL", values ? "" : ", values NULL", shown);
    switch (type) {
    case FMU_REAL: return CALL(what, fmi2SetReal(s->c, vr, nvr, (const fmi2Real *)values));
    case FMU_INTEGER: return CALL(what, fmi2SetInteger(s->c, vr, nvr, (const fmi2Integer *)values));
    case FMU_BOOLEAN: return CALL(what, fmi2SetBoolean(s->c, vr, nvr, (const fmi2Boolean *)values));
    case FMU_STRING: return CALL(what, fmi2SetString(s->c, vr, nvr, (const fmi2String *)values));
    }
#else
    snprintf(what, sizeof what, "fmi3Set%s(nvr = %lu, nValues = %lu%s%s: %s)", type_names[type], (unsigned long)nvr,
             (unsigned long)nvalues, vr ? "" : ", vr NULL", values ? "" : ", values NULL", shown);
    switch (type) {
    case FMU_REAL: return CALL(what, fmi3SetFloat64(s->c, vr, nvr, (const fmi3Float64 *)values, nvalues));
    case FMU_INTEGER: return CALL(what, fmi3SetInt32(s->c, vr, nvr, (const fmi3Int32 *)values, nvalues));
    case FMU_BOOLEAN: return CALL(what, fmi3SetBoolean(s->c, vr, nvr, (const fmi3Boolean *)values, nvalues));
    case FMU_STRING: return CALL(what, fmi3SetString(s->c, vr, nvr, (const fmi3String *)values, nvalues));
    }
#endif
    return 0;
}

/* arrays exactly as long as they claim (the sanitizer catches a read or write past them);
 * sometimes null, and (FMI 3) sometimes with a count of values that is not one per reference */
static void draw_counts(size_t *nvr, size_t *nvalues, int *null_vr, int *null_values)
{
    *nvr = hostile_count();
    *nvalues = *nvr;
#if FUZZ_FMI == 3
    if (chance(8)) *nvalues = *nvr + 1;
    else if (chance(8) && *nvr > 0) *nvalues = *nvr - 1;
#endif
    *null_vr = chance(4);
    *null_values = chance(4);
}

/* exactly n elements (the sanitizer catches an access past them); at least a byte */
static void *array(size_t n, size_t size)
{
    return calloc(n > 0 ? n : 1, n > 0 ? size : 1);
}

/* whether a get or set with these references, arrays and counts must be refused */
static int must_refuse(fmu_type type, const unsigned *vr, size_t nvr, int null_vr, int null_values, size_t nvalues,
                       int for_set)
{
    size_t i;
    if (nvalues != nvr || (nvr > 0 && (null_vr || null_values))) return 1;
    for (i = 0; i < nvr; ++i) {
        const fmu_variable *v = variable(vr[i]);
        if (v == NULL || v->type != type || (for_set && (v->causality == FMU_OUTPUT || v->index < 0))) return 1;
    }
    return 0;
}

static void get(slot *s, fmu_type type, int all)
{
    size_t nvr, nvalues, i;
    int null_vr, null_values, status;
    unsigned *vr;
    unsigned char *values;
    if (all) {
        nvr = 0;
        for (i = 0; i < (size_t)FMU_N_VARIABLES; ++i) nvr += fmu_variables[i].type == type;
        nvalues = nvr;
        null_vr = null_values = 0;
    } else {
        draw_counts(&nvr, &nvalues, &null_vr, &null_values);
    }
    vr = (unsigned *)array(nvr, sizeof *vr);
    values = (unsigned char *)array(nvalues, element_size(type));
    if (all) {
        size_t k = 0;
        for (i = 0; i < (size_t)FMU_N_VARIABLES; ++i) {
            if (fmu_variables[i].type == type) vr[k++] = fmu_variables[i].value_reference;
        }
    } else {
        for (i = 0; i < nvr; ++i) vr[i] = hostile_vr(type, 0);
    }
    status = call_get(s, type, null_vr ? NULL : vr, nvr, null_values ? NULL : values, nvalues);
    if (status <= 1 && must_refuse(type, vr, nvr, null_vr, null_values, nvalues, 0))
        fail("a get returned %s with a wrong value reference, a null array or a wrong count", status_names[status]);
    if (status == 0 && !null_values) {
        for (i = 0; i < nvalues && i < nvr; ++i) {
            const fmu_variable *v = variable(vr[i]);
            if (type == FMU_REAL) {
                const double x = ((const double *)(const void *)values)[i];
                ++outputs_read;
                if (!isfinite(x)) fail("get returned OK and %s = %g", v ? v->name : "?", x);
            } else if (type == FMU_STRING) {
                const char *text = ((const char *const *)(const void *)values)[i];
                if (text == NULL) fail("getString returned OK and a null string for %s", v ? v->name : "?");
                if (strlen(text) >= FMU_STRING_CAPACITY) fail("getString returned an overlong string");
#if FUZZ_FMI == 3
            } else if (type == FMU_BOOLEAN) {
                if (values[i] > 1) fail("getBoolean returned the byte %d, not a bool", values[i]);
#endif
            }
        }
    }
    free(vr);
    free(values);
}

static void set(slot *s, fmu_type type)
{
    size_t nvr, nvalues, i;
    int null_vr, null_values, status, in_range = 1;
    unsigned *vr;
    unsigned char *values;
    char shown[200];
    size_t shown_length = 0;
    draw_counts(&nvr, &nvalues, &null_vr, &null_values);
    if (chance(40)) nvr = nvalues = 1;
    vr = (unsigned *)array(nvr, sizeof *vr);
    values = (unsigned char *)array(nvalues, element_size(type));
    shown[0] = '\0';
    for (i = 0; i < nvr; ++i) vr[i] = hostile_vr(type, 1);
    for (i = 0; i < nvalues; ++i) {
        const fmu_variable *v = i < nvr ? variable(vr[i]) : NULL;
        char one[64] = "";
        switch (type) {
        case FMU_REAL: {
            const double x = hostile_double(v);
            ((double *)(void *)values)[i] = x;
            if (v != NULL && (!isfinite(x) || (v->bounded && !(x >= v->min && x <= v->max)))) in_range = 0;
            snprintf(one, sizeof one, "%s = %.17g", v ? v->name : "?", x);
            break;
        }
        case FMU_INTEGER: {
            const int x = hostile_int(v);
            memcpy(values + i * element_size(type), &x, sizeof x);
            if (v != NULL && v->bounded && !(x >= v->min && x <= v->max)) in_range = 0;
            snprintf(one, sizeof one, "%s = %d", v ? v->name : "?", x);
            break;
        }
        case FMU_BOOLEAN:
#if FUZZ_FMI == 2
        {
            const int x = chance(50) ? (int)below(2) : (int)(unsigned)next_u64();
            memcpy(values + i * element_size(type), &x, sizeof x);
            snprintf(one, sizeof one, "%d", x);
        }
#else
            /* any byte: the FMU reads a C bool as a byte */
            values[i] = chance(50) ? (unsigned char)below(2) : (unsigned char)below(256);
            snprintf(one, sizeof one, "byte %d", values[i]);
#endif
            break;
        case FMU_STRING: {
            const char *x = hostile_string();
            memcpy(values + i * element_size(type), &x, sizeof x);
            snprintf(one, sizeof one, "\"%.20s\"%s", x ? x : "NULL", x && strlen(x) > 20 ? "..." : "");
            break;
        }
        }
        if (shown_length + strlen(one) + 3 < sizeof shown) {
            shown_length += (size_t)snprintf(shown + shown_length, sizeof shown - shown_length, "%s%s",
                                             i > 0 ? ", " : "", one);
        }
    }
    status = call_set(s, type, null_vr ? NULL : vr, nvr, null_values ? NULL : values, nvalues, shown);
    if (status >= 3) ++sets_refused;
    if (status <= 1 && !in_range) fail("a set returned %s with a value outside its variable's range",
                                       status_names[status]);
    if (status <= 1 && must_refuse(type, vr, nvr, null_vr, null_values, nvalues, 1))
        fail("a set returned %s with a wrong value reference, a null array or a wrong count", status_names[status]);
    free(vr);
    free(values);
}

/* the inputs a master would set before a step: in range, near the start values */
static void set_inputs(slot *s)
{
    unsigned vr[FMU_N_VARIABLES];
    double values[FMU_N_VARIABLES];
    size_t n = 0;
    int k;
    for (k = 0; k < FMU_N_VARIABLES; ++k) {
        const fmu_variable *v = &fmu_variables[k];
        if (v->type == FMU_REAL && v->causality == FMU_INPUT) {
            const double start = fmu_real_start[v->index];
            double x = start + uniform(-1e-3, 1e-3) * (chance(10) ? 1e3 : 1.0);
            if (x < v->min) x = v->min;
            if (x > v->max) x = v->max;
            vr[n] = v->value_reference;
            values[n++] = x;
        }
    }
    if (n > 0) call_set(s, FMU_REAL, vr, n, values, n, "inputs near their start values");
}

/* ---------------------------------------------------------------- everything else */

static void unsupported(slot *s)
{
#if FUZZ_FMI == 2
    fmi2Real real = 0.0;
    fmi2Integer integer = 0;
    fmi2Status status_value = fmi2OK;
    switch (below(12)) {
    case 0: CALL("fmi2GetFMUstate(NULL)", fmi2GetFMUstate(s->c, NULL)); break;
    case 1: CALL("fmi2SetFMUstate(NULL)", fmi2SetFMUstate(s->c, NULL)); break;
    case 2: CALL("fmi2GetStatus(NULL)", fmi2GetStatus(s->c, fmi2DoStepStatus, NULL)); break;
    case 3: {
        const int status = CALL("fmi2GetRealStatus(lastSuccessfulTime)",
                                fmi2GetRealStatus(s->c, fmi2LastSuccessfulTime, &real));
        if (status == 0 && !isfinite(real)) fail("fmi2GetRealStatus: OK with %g", real);
        break;
    }
    case 4: CALL("fmi2GetRealStatus(lastSuccessfulTime, NULL)", fmi2GetRealStatus(s->c, fmi2LastSuccessfulTime, NULL));
        break;
    case 5: CALL("fmi2GetIntegerStatus", fmi2GetIntegerStatus(s->c, fmi2DoStepStatus, &integer)); break;
    case 6: CALL("fmi2CancelStep", fmi2CancelStep(s->c)); break;
    case 7: CALL("fmi2SetRealInputDerivatives(NULL)", fmi2SetRealInputDerivatives(s->c, NULL, 3, NULL, NULL)); break;
    case 8: CALL("fmi2GetDirectionalDerivative(NULL)",
                 fmi2GetDirectionalDerivative(s->c, NULL, 2, NULL, 2, NULL, NULL)); break;
    case 9: CALL("fmi2SetDebugLogging(on, 3, NULL)", fmi2SetDebugLogging(s->c, fmi2True, 3, NULL)); break;
    case 10: CALL("fmi2SetDebugLogging(off)", fmi2SetDebugLogging(s->c, fmi2False, 0, NULL)); break;
    default:
        note("fmi2GetVersion %s, fmi2GetTypesPlatform %s\n", fmi2GetVersion(), fmi2GetTypesPlatform());
        CALL("fmi2GetStatus", fmi2GetStatus(s->c, fmi2PendingStatus, &status_value));
        break;
    }
#else
    size_t n = 0;
    switch (below(12)) {
    case 0: CALL("fmi3GetFloat32(NULL)", fmi3GetFloat32(s->c, NULL, 1, NULL, 1)); break;
    case 1: CALL("fmi3GetBinary(NULL)", fmi3GetBinary(s->c, NULL, 2, NULL, NULL, 2)); break;
    case 2: CALL("fmi3GetClock(NULL)", fmi3GetClock(s->c, NULL, 2, NULL)); break;
    case 3: CALL("fmi3EnterEventMode", fmi3EnterEventMode(s->c)); break;
    case 4: CALL("fmi3EnterStepMode", fmi3EnterStepMode(s->c)); break;
    case 5: CALL("fmi3GetFMUState(NULL)", fmi3GetFMUState(s->c, NULL)); break;
    case 6: CALL("fmi3GetNumberOfContinuousStates", fmi3GetNumberOfContinuousStates(s->c, &n)); break;
    case 7: CALL("fmi3UpdateDiscreteStates(NULL)", fmi3UpdateDiscreteStates(s->c, NULL, NULL, NULL, NULL, NULL, NULL));
        break;
    case 8: CALL("fmi3SetDebugLogging(on, 3, NULL)", fmi3SetDebugLogging(s->c, fmi3True, 3, NULL)); break;
    case 9: CALL("fmi3SetDebugLogging(off)", fmi3SetDebugLogging(s->c, fmi3False, 0, NULL)); break;
    case 10: {
        fmi3Instance other;
        note("fmi3InstantiateModelExchange\n");
        begin();
        other = fmi3InstantiateModelExchange("me", FMU_INSTANTIATION_TOKEN, resource_directory, fmi3False, fmi3False,
                                             NULL, logger);
        if (other != NULL) fail("fmi3InstantiateModelExchange returned an instance");
        end("fmi3InstantiateModelExchange", 3, 1);
        break;
    }
    default:
        note("fmi3GetVersion %s\n", fmi3GetVersion());
        CALL("fmi3GetShiftDecimal(NULL)", fmi3GetShiftDecimal(s->c, NULL, 1, NULL));
        break;
    }
#endif
}

static void terminate(slot *s)
{
#if FUZZ_FMI == 2
    const int status = CALL("fmi2Terminate", fmi2Terminate(s->c));
#else
    const int status = CALL("fmi3Terminate", fmi3Terminate(s->c));
#endif
    if (status < 3) s->phase = TERMINATED;
}

static void reset(slot *s)
{
#if FUZZ_FMI == 2
    const int status = CALL("fmi2Reset", fmi2Reset(s->c));
#else
    const int status = CALL("fmi3Reset", fmi3Reset(s->c));
#endif
    if (status < 3) {
        s->phase = INSTANTIATED;
        s->time = 0.0;
    }
}

/* one call (or a short legal run) on slot s, steered by the phase the driver believes it in */
static void act(slot *s)
{
    const unsigned r = below(100);
    if (s->c == NULL && r < 60) {
        if (chance(85) || s->phase != NONE) instantiate(s);
        else note("(calls on a null instance follow)\n");
        if (s->c == NULL) return;
    }
    if (r >= 90) { /* anything, whatever the phase */
        switch (below(14)) {
        case 0: enter_initialization(s); break;
        case 1: exit_initialization(s); break;
        case 2: do_step(s, hostile_step()); break;
        case 3: terminate(s); break;
        case 4: reset(s); break;
        case 5: if (s->c != NULL) free_slot(s); break;
        case 6: get(s, types[below(4)], 0); break;
        case 7: set(s, types[below(4)]); break;
        case 8: get(s, FMU_REAL, 1); break;
        default: unsupported(s); break;
        }
        return;
    }
    switch (s->phase) {
    case NONE:
    case INSTANTIATED:
        if (r < 45) set(s, types[below(4)]);
        else if (r < 50) get(s, types[below(4)], 0);
        else enter_initialization(s);
        break;
    case INITIALIZATION:
        if (r < 35) set(s, types[below(4)]);
        else if (r < 55) get(s, types[below(4)], chance(50));
        else exit_initialization(s);
        break;
    case STEPPING:
        if (r < 15) set(s, types[below(4)]);
        else if (r < 30) get(s, types[below(4)], chance(70));
        else if (r < 45) {
            int k, n = 1 + (int)below(40);
            const double step = chance(80) ? 1e-3 : hostile_step();
            for (k = 0; k < n && s->phase == STEPPING; ++k) {
                set_inputs(s);
                do_step(s, step);
                get(s, FMU_REAL, 1);
            }
        } else if (r < 80) do_step(s, hostile_step());
        else if (r < 84) terminate(s);
        else if (r < 87) reset(s);
        else unsupported(s);
        break;
    case TERMINATED:
        if (r < 30) get(s, types[below(4)], chance(50));
        else if (r < 60) reset(s);
        else if (r < 70) free_slot(s);
        else unsupported(s);
        break;
    }
}

static void run_sequence(void)
{
    slot slots[2];
    int k, length = 5 + (int)below(60);
    memset(slots, 0, sizeof slots);
    for (k = 0; k < 2; ++k) slots[k].phase = INSTANTIATED; /* instantiate first */
    for (k = 0; k < length; ++k) {
        const int which = chance(85) ? 0 : 1;
        note("[%d] ", which);
        act(&slots[which]);
    }
    for (k = 0; k < 2; ++k) {
        if (slots[k].c != NULL) free_slot(&slots[k]);
    }
}

#if defined(__SANITIZE_ADDRESS__)
static void on_sanitizer_death(void)
{
    note("FAILURE: the sanitizer stopped the run (its report is above)\n");
    print_trace();
}

/* UBSan (its own runtime, with its own death callback) calls this on each report; the run then
 * stops (-fno-sanitize-recover) */
void __ubsan_on_report(void);
void __ubsan_on_report(void)
{
    note("FAILURE: undefined behaviour (UBSan's report follows)\n");
    print_trace();
}
#endif

int main(int argc, char **argv)
{
    long count, first = 0, k;
    if (argc < 4) {
        fprintf(stderr, "usage: %s RESOURCE_DIR SEED COUNT [FIRST]\n", argv[0]);
        return 2;
    }
    resource_directory = argv[1];
    run_seed = strtoull(argv[2], NULL, 10);
    count = strtol(argv[3], NULL, 10);
    if (argc > 4) first = strtol(argv[4], NULL, 10);
    snprintf(resource_uri, sizeof resource_uri, "file://%s", resource_directory);
    memset(long_text, 'a', sizeof long_text - 1);
    long_text[sizeof long_text - 1] = '\0';
#if defined(__SANITIZE_ADDRESS__)
    __sanitizer_set_death_callback(on_sanitizer_death);
#endif
    for (k = first; k < first + count; ++k) {
        sequence_number = k;
        rng_state = run_seed * 0x9E3779B97F4A7C15ull + (unsigned long long)k * 0xD1B54A32D192ED03ull + 1;
        trace_length = 0;
        run_sequence();
    }
    printf("fuzz_fmi (FMI %d, %s): %ld sequences, %ld calls (%ld errors, %ld sets refused, %ld steps, %ld Float64 "
           "values read), no failure\n", FUZZ_FMI, FMU_MODEL_NAME, count, calls, errors, sets_refused, steps_done,
           outputs_read);
    return 0;
}
