/* The FMI-version-independent core of the Gantry-Tau FMUs (see fmu_core.h). */
#include "fmu_core.h"
#define FMU_CORE_DEFINITIONS
#include "config.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *fmu_phase_name(fmu_phase phase)
{
    switch (phase) {
    case FMU_INSTANTIATED: return "instantiated";
    case FMU_INITIALIZATION: return "initialization mode";
    case FMU_STEP_MODE: return "step mode";
    case FMU_TERMINATED: return "terminated";
    case FMU_FAILED: return "failed";
    }
    return "unknown";
}

void fmu_log(const fmu_instance *instance, fmu_status status, const char *format, ...)
{
    char message[1024];
    va_list args;
    if (instance == NULL || instance->log == NULL) return;
    /* errors are always logged; the rest only with debug logging on */
    if (!instance->logging_on && status < FMU_WARNING) return;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    instance->log(instance->log_environment, instance->name, status, status >= FMU_ERROR ? "logStatusError" : "logAll",
                  message);
}

static void fmu_copy(char *target, size_t capacity, const char *source)
{
    size_t n = source ? strlen(source) : 0;
    if (n >= capacity) n = capacity - 1;
    if (n > 0) memcpy(target, source, n);
    target[n] = '\0';
}

static void fmu_start_values(fmu_instance *instance)
{
    int i;
    for (i = 0; i < FMU_N_REALS; ++i) instance->reals[i] = fmu_real_start[i];
    for (i = 0; i < FMU_N_INTEGERS; ++i) instance->integers[i] = fmu_integer_start[i];
    for (i = 0; i < FMU_N_BOOLEANS; ++i) instance->booleans[i] = fmu_boolean_start[i];
    for (i = 0; i < FMU_N_STRINGS; ++i) fmu_copy(instance->strings[i], FMU_STRING_CAPACITY, fmu_string_start[i]);
    instance->time = 0.0;
    instance->stop_time = 0.0;
    instance->stop_time_defined = 0;
    model_reset(instance);
}

fmu_instance *fmu_instantiate(const char *name, const char *token, const char *resource_directory, fmu_logger log,
                              void *log_environment, int logging_on, size_t boolean_size)
{
    fmu_instance *instance;
    if (token == NULL || strcmp(token, FMU_INSTANTIATION_TOKEN) != 0) {
        if (log != NULL) {
            char message[512];
            snprintf(message, sizeof message, "wrong instantiation token / GUID %s: this is %s %s",
                     token ? token : "(null)", FMU_MODEL_NAME, FMU_INSTANTIATION_TOKEN);
            log(log_environment, name ? name : "", FMU_ERROR, "logStatusError", message);
        }
        return NULL;
    }
    instance = (fmu_instance *)calloc(1, sizeof *instance);
    if (instance == NULL) return NULL;
    fmu_copy(instance->name, sizeof instance->name, name ? name : FMU_MODEL_NAME);
    fmu_copy(instance->resource_directory, sizeof instance->resource_directory, resource_directory);
    instance->log = log;
    instance->log_environment = log_environment;
    instance->logging_on = logging_on;
    instance->boolean_size = boolean_size == 1 ? 1 : sizeof(int);
    fmu_start_values(instance);
    instance->phase = FMU_INSTANTIATED;
    return instance;
}

void fmu_free(fmu_instance *instance)
{
    free(instance);
}

int fmu_allowed(fmu_instance *instance, const char *function, int phases)
{
    if (instance == NULL) return 0;
    if (!(instance->phase & phases)) {
        fmu_log(instance, FMU_ERROR, "%s must not be called in %s", function, fmu_phase_name(instance->phase));
        return 0;
    }
    return 1;
}

fmu_status fmu_reset(fmu_instance *instance)
{
    fmu_start_values(instance);
    instance->phase = FMU_INSTANTIATED;
    return FMU_OK;
}

fmu_status fmu_setup(fmu_instance *instance, double start_time, int stop_time_defined, double stop_time)
{
    if (!isfinite(start_time) || (stop_time_defined && (!isfinite(stop_time) || stop_time < start_time))) {
        fmu_log(instance, FMU_ERROR, "invalid experiment: start time %g, stop time %g", start_time, stop_time);
        return FMU_ERROR;
    }
    instance->time = start_time;
    instance->stop_time_defined = stop_time_defined;
    instance->stop_time = stop_time;
    return FMU_OK;
}

/* The one check of what a model computed: every Real output finite. Logs the first that is not. */
static int fmu_outputs_finite(fmu_instance *instance, const char *when)
{
    int k;
    for (k = 0; k < FMU_N_VARIABLES; ++k) {
        const fmu_variable *v = &fmu_variables[k];
        if (v->type == FMU_REAL && v->causality == FMU_OUTPUT && v->index >= 0
            && !isfinite(instance->reals[v->index])) {
            fmu_log(instance, FMU_ERROR, "%s: the model computed %s = %g, not a finite number; the outputs keep their "
                    "previous values", when, v->name, instance->reals[v->index]);
            return 0;
        }
    }
    return 1;
}

/* model_initialize or model_do_step (time, step): when it fails or leaves an output that is not
 * finite, the variables are put back as they were before it and the call is an error. */
static fmu_status fmu_run_model(fmu_instance *instance, const char *when, int initialize, double time, double step)
{
    double reals[FMU_N_REALS + 1];
    int integers[FMU_N_INTEGERS + 1], booleans[FMU_N_BOOLEANS + 1];
    fmu_status status;
    memcpy(reals, instance->reals, sizeof reals);
    memcpy(integers, instance->integers, sizeof integers);
    memcpy(booleans, instance->booleans, sizeof booleans);
    status = initialize ? model_initialize(instance) : model_do_step(instance, time, step);
    if (status < FMU_ERROR && !fmu_outputs_finite(instance, when)) status = FMU_ERROR;
    if (status >= FMU_ERROR) {
        memcpy(instance->reals, reals, sizeof reals);
        memcpy(instance->integers, integers, sizeof integers);
        memcpy(instance->booleans, booleans, sizeof booleans);
    }
    return status;
}

fmu_status fmu_enter_initialization(fmu_instance *instance)
{
    instance->phase = FMU_INITIALIZATION;
    instance->initial_outputs_stale = 1;
    return FMU_OK;
}

fmu_status fmu_exit_initialization(fmu_instance *instance)
{
    const fmu_status status = fmu_run_model(instance, "exitInitializationMode", 1, 0.0, 0.0);
    instance->initial_outputs_stale = 0;
    instance->phase = status >= FMU_ERROR ? FMU_FAILED : FMU_STEP_MODE;
    return status;
}

fmu_status fmu_do_step(fmu_instance *instance, double time, double step)
{
    fmu_status status;
    char when[96];
    if (!isfinite(time) || !isfinite(step) || !(step > 0.0) || !isfinite(time + step)) {
        fmu_log(instance, FMU_ERROR, "doStep at t = %g with step %g: the step must be positive and finite, and so "
                "must its end", time, step);
        return FMU_ERROR;
    }
    if (fabs(time - instance->time) > 1e-9 * fmax(1.0, fabs(time))) {
        fmu_log(instance, FMU_ERROR, "doStep from t = %.17g, but the FMU is at t = %.17g", time, instance->time);
        return FMU_ERROR;
    }
    if (instance->stop_time_defined && time + step > instance->stop_time * (1.0 + 1e-12) + 1e-12) {
        fmu_log(instance, FMU_ERROR, "doStep to t = %.17g passes the stop time %.17g", time + step,
                instance->stop_time);
        return FMU_ERROR;
    }
    snprintf(when, sizeof when, "doStep from t = %.17g by %.17g", time, step);
    status = fmu_run_model(instance, when, 0, time, step);
    if (status >= FMU_ERROR) {
        instance->phase = FMU_FAILED;
        return status;
    }
    if (status == FMU_DISCARD) return status; /* the step was not made: time stays at the last good point */
    instance->time = time + step;
    return status;
}

fmu_status fmu_terminate(fmu_instance *instance)
{
    instance->phase = FMU_TERMINATED;
    return FMU_OK;
}

static const fmu_variable *fmu_find(unsigned int vr)
{
    int lo = 0, hi = FMU_N_VARIABLES - 1;
    while (lo <= hi) {
        const int mid = (lo + hi) / 2;
        if (fmu_variables[mid].value_reference == vr) return &fmu_variables[mid];
        if (fmu_variables[mid].value_reference < vr) lo = mid + 1;
        else hi = mid - 1;
    }
    return NULL;
}

static const char *fmu_type_name(fmu_type type)
{
    static const char *const names[] = { "Real", "Integer", "Boolean", "String" };
    return names[type];
}

fmu_status fmu_check_arrays(fmu_instance *instance, const char *function, const unsigned int *vr, size_t nvr,
                            const void *values, size_t nvalues)
{
    if ((nvr > 0 && vr == NULL) || (nvalues > 0 && values == NULL)) {
        fmu_log(instance, FMU_ERROR, "%s: null array (%s) for %lu value references and %lu values", function,
                nvr > 0 && vr == NULL ? "valueReferences" : "values", (unsigned long)nvr, (unsigned long)nvalues);
        return FMU_ERROR;
    }
    if (nvalues != nvr) {
        fmu_log(instance, FMU_ERROR, "%s: %lu values for %lu value references (every variable is a scalar: one value "
                "each)", function, (unsigned long)nvalues, (unsigned long)nvr);
        return FMU_ERROR;
    }
    return FMU_OK;
}

/* v, by value reference, of the type asked; NULL (logged) if there is none */
static const fmu_variable *fmu_lookup(fmu_instance *instance, const char *function, fmu_type type, unsigned int vr)
{
    const fmu_variable *v = fmu_find(vr);
    if (v == NULL || v->type != type) {
        fmu_log(instance, FMU_ERROR, "%s: no %s variable has value reference %u", function, fmu_type_name(type), vr);
        return NULL;
    }
    return v;
}

fmu_status fmu_get(fmu_instance *instance, const char *function, fmu_type type, const unsigned int *vr, size_t nvr,
                   void *values, size_t nvalues)
{
    size_t i;
    if (fmu_check_arrays(instance, function, vr, nvr, values, nvalues) != FMU_OK) return FMU_ERROR;
    for (i = 0; i < nvr; ++i) {
        if (fmu_lookup(instance, function, type, vr[i]) == NULL) return FMU_ERROR;
    }
    if (nvr > 0 && instance->phase == FMU_INITIALIZATION && instance->initial_outputs_stale) {
        char when[96];
        fmu_status status;
        snprintf(when, sizeof when, "%s in initialization mode", function);
        status = fmu_run_model(instance, when, 1, 0.0, 0.0);
        if (status >= FMU_ERROR) return status;
        instance->initial_outputs_stale = 0;
    }
    for (i = 0; i < nvr; ++i) {
        const fmu_variable *v = fmu_find(vr[i]);
        switch (type) {
        case FMU_REAL: ((double *)values)[i] = v->index < 0 ? instance->time : instance->reals[v->index]; break;
        case FMU_INTEGER: ((int *)values)[i] = instance->integers[v->index]; break;
        case FMU_BOOLEAN:
            if (instance->boolean_size == 1) ((unsigned char *)values)[i] = instance->booleans[v->index] != 0;
            else ((int *)values)[i] = instance->booleans[v->index] != 0;
            break;
        case FMU_STRING: ((const char **)values)[i] = instance->strings[v->index]; break;
        }
    }
    return FMU_OK;
}

/* a value as the log shows it: %g, or every digit for an Integer or where %g would round it into
 * the range */
static void fmu_format_value(char *text, size_t capacity, double value, const fmu_variable *v)
{
    double shown;
    snprintf(text, capacity, "%g", value);
    shown = strtod(text, NULL);
    if (v->type == FMU_INTEGER || (shown >= v->min && shown <= v->max)) snprintf(text, capacity, "%.17g", value);
}

/* the value of element i of a set, as a double (Real, Integer, Boolean); 0 for a String */
static double fmu_numeric(const fmu_instance *instance, fmu_type type, const void *values, size_t i)
{
    switch (type) {
    case FMU_REAL: return ((const double *)values)[i];
    case FMU_INTEGER: return (double)((const int *)values)[i];
    case FMU_BOOLEAN:
        return instance->boolean_size == 1 ? (double)(((const unsigned char *)values)[i] != 0)
                                           : (double)(((const int *)values)[i] != 0);
    case FMU_STRING: break;
    }
    return 0.0;
}

/* whether element i may be set into v now; logs why not */
static int fmu_settable(fmu_instance *instance, const char *function, const fmu_variable *v, fmu_type type,
                        const void *values, size_t i)
{
    if (v->causality == FMU_OUTPUT || v->index < 0) {
        fmu_log(instance, FMU_ERROR, "%s: %s is an output and cannot be set", function, v->name);
        return 0;
    }
    if (v->variability == FMU_FIXED && !(instance->phase & (FMU_INSTANTIATED | FMU_INITIALIZATION))) {
        fmu_log(instance, FMU_ERROR, "%s: %s is a fixed parameter and cannot be set after initialization", function,
                v->name);
        return 0;
    }
    if (type == FMU_STRING) {
        const char *value = ((const char *const *)values)[i];
        if (value == NULL || strlen(value) >= FMU_STRING_CAPACITY) {
            fmu_log(instance, FMU_ERROR, "%s: %s: missing or longer than %d characters", function, v->name,
                    FMU_STRING_CAPACITY - 1);
            return 0;
        }
        return 1;
    }
    {
        const double value = fmu_numeric(instance, type, values, i);
        if (!isfinite(value)) {
            fmu_log(instance, FMU_ERROR, "%s: %s: %g is not a finite number", function, v->name, value);
            return 0;
        }
        if (v->bounded && !(value >= v->min && value <= v->max)) {
            char text[40];
            fmu_format_value(text, sizeof text, value, v);
            fmu_log(instance, FMU_ERROR, "%s: %s = %s is outside its range [%g, %g]%s%s", function, v->name, text,
                    v->min, v->max, v->unit[0] != '\0' ? " " : "", v->unit);
            return 0;
        }
    }
    return 1;
}

fmu_status fmu_set(fmu_instance *instance, const char *function, fmu_type type, const unsigned int *vr, size_t nvr,
                   const void *values, size_t nvalues)
{
    size_t i;
    if (fmu_check_arrays(instance, function, vr, nvr, values, nvalues) != FMU_OK) return FMU_ERROR;
    /* every element checked before any is set */
    for (i = 0; i < nvr; ++i) {
        const fmu_variable *v = fmu_lookup(instance, function, type, vr[i]);
        if (v == NULL || !fmu_settable(instance, function, v, type, values, i)) return FMU_ERROR;
    }
    for (i = 0; i < nvr; ++i) {
        const fmu_variable *v = fmu_find(vr[i]);
        switch (type) {
        case FMU_REAL: instance->reals[v->index] = ((const double *)values)[i]; break;
        case FMU_INTEGER: instance->integers[v->index] = ((const int *)values)[i]; break;
        case FMU_BOOLEAN: instance->booleans[v->index] = fmu_numeric(instance, type, values, i) != 0.0; break;
        case FMU_STRING:
            fmu_copy(instance->strings[v->index], FMU_STRING_CAPACITY, ((const char *const *)values)[i]);
            break;
        }
    }
    if (nvr > 0 && instance->phase == FMU_INITIALIZATION) instance->initial_outputs_stale = 1;
    return FMU_OK;
}

/* ---------------------------------------------------------------- FMU state */

struct fmu_state {
    fmu_phase phase;
    double time, stop_time;
    int stop_time_defined, initial_outputs_stale;
    double reals[FMU_N_REALS + 1];
    int integers[FMU_N_INTEGERS + 1];
    int booleans[FMU_N_BOOLEANS + 1];
    char strings[FMU_N_STRINGS + 1][FMU_STRING_CAPACITY];
    model_state model;
};

#define FMU_STATE_FORMAT "gantrytau-fmu-state 1"
#define FMU_STATE_HEADER 128 /* the format, the token (NUL-padded) and the size, in this many bytes */

/* The fields a state holds, in one list for both directions of the copy (each has the same
 * type in fmu_instance and in fmu_state). */
#define FMU_STATE_FIELDS(COPY)                                                                                   \
    COPY(phase) COPY(time) COPY(stop_time) COPY(stop_time_defined) COPY(initial_outputs_stale) COPY(reals)       \
    COPY(integers) COPY(booleans) COPY(strings) COPY(model)
#define FMU_TO_STATE(field) memcpy(&s->field, &m->field, sizeof s->field);
#define FMU_TO_INSTANCE(field) memcpy(&m->field, &s->field, sizeof m->field);

static void state_of(const fmu_instance *m, fmu_state *s) { FMU_STATE_FIELDS(FMU_TO_STATE) }

static void restore(fmu_instance *m, const fmu_state *s) { FMU_STATE_FIELDS(FMU_TO_INSTANCE) }

fmu_status fmu_get_state(fmu_instance *m, const char *function, fmu_state **state)
{
    if (!fmu_allowed(m, function, FMU_INITIALIZATION | FMU_STEP_MODE | FMU_TERMINATED)) return FMU_ERROR;
    if (state == NULL) {
        fmu_log(m, FMU_ERROR, "%s: the state argument is NULL", function);
        return FMU_ERROR;
    }
    if (*state == NULL) *state = (fmu_state *)calloc(1, sizeof **state); /* else: overwrite the one given */
    if (*state == NULL) {
        fmu_log(m, FMU_ERROR, "%s: out of memory for a state of %lu bytes", function, (unsigned long)sizeof **state);
        return FMU_ERROR;
    }
    state_of(m, *state);
    return FMU_OK;
}

fmu_status fmu_set_state(fmu_instance *m, const char *function, const fmu_state *s)
{
    if (!fmu_allowed(m, function, FMU_INSTANTIATED | FMU_INITIALIZATION | FMU_STEP_MODE | FMU_TERMINATED)) {
        return FMU_ERROR;
    }
    if (s == NULL) {
        fmu_log(m, FMU_ERROR, "%s: the state is NULL", function);
        return FMU_ERROR;
    }
    restore(m, s);
    return FMU_OK;
}

fmu_status fmu_free_state(fmu_instance *m, const char *function, fmu_state **state)
{
    if (m == NULL) return FMU_ERROR;
    if (state == NULL) {
        fmu_log(m, FMU_ERROR, "%s: the state argument is NULL", function);
        return FMU_ERROR;
    }
    free(*state);
    *state = NULL;
    return FMU_OK;
}

fmu_status fmu_serialized_state_size(fmu_instance *m, const char *function, const fmu_state *state, size_t *size)
{
    if (m == NULL) return FMU_ERROR;
    if (state == NULL || size == NULL) {
        fmu_log(m, FMU_ERROR, "%s: the state or the size argument is NULL", function);
        return FMU_ERROR;
    }
    *size = FMU_STATE_HEADER + sizeof(fmu_state);
    return FMU_OK;
}

static void state_header(unsigned char header[FMU_STATE_HEADER])
{
    const unsigned long long size = (unsigned long long)sizeof(fmu_state);
    int k;
    memset(header, 0, FMU_STATE_HEADER);
    memcpy(header, FMU_STATE_FORMAT, strlen(FMU_STATE_FORMAT));
    memcpy(header + 32, FMU_INSTANTIATION_TOKEN, strlen(FMU_INSTANTIATION_TOKEN));
    for (k = 0; k < 8; ++k) header[FMU_STATE_HEADER - 8 + k] = (unsigned char)((size >> (8 * k)) & 0xffu);
}

fmu_status fmu_serialize_state(fmu_instance *m, const char *function, const fmu_state *state, unsigned char *bytes,
                               size_t size)
{
    if (m == NULL) return FMU_ERROR;
    if (state == NULL || bytes == NULL || size != FMU_STATE_HEADER + sizeof(fmu_state)) {
        fmu_log(m, FMU_ERROR, "%s: needs a state and %lu bytes (SerializedFMUstateSize), got %lu", function,
                (unsigned long)(FMU_STATE_HEADER + sizeof(fmu_state)), (unsigned long)size);
        return FMU_ERROR;
    }
    state_header(bytes);
    memcpy(bytes + FMU_STATE_HEADER, state, sizeof(fmu_state));
    return FMU_OK;
}

fmu_status fmu_deserialize_state(fmu_instance *m, const char *function, const unsigned char *bytes, size_t size,
                                 fmu_state **state)
{
    unsigned char expected[FMU_STATE_HEADER];
    if (m == NULL) return FMU_ERROR;
    if (bytes == NULL || state == NULL) {
        fmu_log(m, FMU_ERROR, "%s: the bytes or the state argument is NULL", function);
        return FMU_ERROR;
    }
    state_header(expected);
    if (size != FMU_STATE_HEADER + sizeof(fmu_state) || memcmp(bytes, expected, FMU_STATE_HEADER) != 0) {
        fmu_log(m, FMU_ERROR, "%s: these %lu bytes are not a state serialized by this FMU (" FMU_STATE_FORMAT
                ", token " FMU_INSTANTIATION_TOKEN ", %lu bytes)", function, (unsigned long)size,
                (unsigned long)(FMU_STATE_HEADER + sizeof(fmu_state)));
        return FMU_ERROR;
    }
    *state = (fmu_state *)calloc(1, sizeof **state);
    if (*state == NULL) {
        fmu_log(m, FMU_ERROR, "%s: out of memory for a state of %lu bytes", function, (unsigned long)sizeof **state);
        return FMU_ERROR;
    }
    memcpy(*state, bytes + FMU_STATE_HEADER, sizeof(fmu_state));
    return FMU_OK;
}
